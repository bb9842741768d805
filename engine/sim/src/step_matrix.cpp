#include "step_matrix.h"

#include <algorithm>
#include <cstring>

#include "softbench/common/check.h"

namespace sb::sim::detail {
namespace {

Eigen::Vector3d Eig(const btVector3& v) { return {v.x(), v.y(), v.z()}; }

Mat3d Eig(const btMatrix3x3& m) {
  Mat3d r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r(i, j) = m[i][j];
  return r;
}

}  // namespace

// ---- StepMatrix ---------------------------------------------------------------------------

StepMatrix::StepMatrix(int num_nodes, const std::vector<std::pair<int, int>>& pairs) : n_(num_nodes) {
  std::vector<std::vector<int>> nb(static_cast<size_t>(n_));
  for (int i = 0; i < n_; ++i) nb[static_cast<size_t>(i)].push_back(i);
  for (const auto& [a, b] : pairs) {
    SB_CHECK(a >= 0 && a < n_ && b >= 0 && b < n_);
    nb[static_cast<size_t>(a)].push_back(b);
    nb[static_cast<size_t>(b)].push_back(a);
  }
  row_start_.assign(static_cast<size_t>(n_) + 1, 0);
  for (int i = 0; i < n_; ++i) {
    auto& r = nb[static_cast<size_t>(i)];
    std::sort(r.begin(), r.end());
    r.erase(std::unique(r.begin(), r.end()), r.end());
    row_start_[static_cast<size_t>(i) + 1] = row_start_[static_cast<size_t>(i)] + static_cast<int>(r.size());
    col_.insert(col_.end(), r.begin(), r.end());
  }
  diag_.resize(static_cast<size_t>(n_));
  for (int i = 0; i < n_; ++i) diag_[static_cast<size_t>(i)] = BlockId(i, i);
  blocks_.assign(col_.size(), Mat3d::Zero());

  // Scalar CSC pattern: column 3j+c holds rows 3k+r for the sorted neighbours k of j.
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(col_.size() * 9);
  for (int j = 0; j < n_; ++j)
    for (int c = 0; c < 3; ++c)
      for (int id = row_start_[static_cast<size_t>(j)]; id < row_start_[static_cast<size_t>(j) + 1]; ++id)
        for (int r = 0; r < 3; ++r) t.emplace_back(3 * col_[static_cast<size_t>(id)] + r, 3 * j + c, 1.0);
  scalar_.resize(3 * n_, 3 * n_);
  scalar_.setFromTriplets(t.begin(), t.end());
  scalar_.makeCompressed();
  SB_CHECK(scalar_.nonZeros() == static_cast<Eigen::Index>(col_.size() * 9));
}

int StepMatrix::BlockId(int i, int j) const {
  const auto b = col_.begin() + row_start_[static_cast<size_t>(i)];
  const auto e = col_.begin() + row_start_[static_cast<size_t>(i) + 1];
  const auto it = std::lower_bound(b, e, j);
  SB_CHECK(it != e && *it == j);
  return static_cast<int>(it - col_.begin());
}

void StepMatrix::SetZero() {
  for (Mat3d& b : blocks_) b.setZero();
}

const Eigen::SparseMatrix<double>& StepMatrix::Scalar(const std::vector<char>& held) {
  // Entries in the pattern's order: column (j, c), neighbour k, row r → A(3k+r, 3j+c),
  // which by symmetry is block (j, k) at (c, r).
  double* v = scalar_.valuePtr();
  for (int j = 0; j < n_; ++j)
    for (int c = 0; c < 3; ++c)
      for (int id = row_start_[static_cast<size_t>(j)]; id < row_start_[static_cast<size_t>(j) + 1]; ++id) {
        const int k = col_[static_cast<size_t>(id)];
        const bool cut = held[static_cast<size_t>(j)] || held[static_cast<size_t>(k)];
        for (int r = 0; r < 3; ++r) *v++ = cut ? (k == j && r == c ? 1.0 : 0.0) : blocks_[static_cast<size_t>(id)](c, r);
      }
  return scalar_;
}

Eigen::VectorXd StepMatrix::Multiply(const Eigen::VectorXd& x) const {
  Eigen::VectorXd y = Eigen::VectorXd::Zero(3 * n_);
  for (int i = 0; i < n_; ++i)
    for (int id = row_start_[static_cast<size_t>(i)]; id < row_start_[static_cast<size_t>(i) + 1]; ++id)
      y.segment<3>(3 * i) += blocks_[static_cast<size_t>(id)] * x.segment<3>(3 * col_[static_cast<size_t>(id)]);
  return y;
}

// ---- StepCholeskyPreconditioner -----------------------------------------------------------

StepCholeskyPreconditioner::StepCholeskyPreconditioner(btSoftBody* body, const StepMatrixTerms& terms,
                                                       const std::vector<std::pair<int, int>>& pairs)
    : body_(body), terms_(terms), A_(body->m_nodes.size(), pairs) {
  const int N = body_->m_nodes.size();
  held_.assign(static_cast<size_t>(N), 0);
  rhs_.resize(3 * N);
  sol_.resize(3 * N);
  if (!terms_.tets) return;
  const btSoftBody::Node* n0 = &body_->m_nodes[0];
  for (int t = 0; t < body_->m_tetras.size(); ++t) {
    const btSoftBody::Tetra& tet = body_->m_tetras[t];
    // Bullet's F = Ds·Dm⁻¹ with Ds = [x1−x0, x2−x0, x3−x0]: node a ≥ 1 has gradient
    // row a−1 of Dm⁻¹, node 0 minus their sum.
    std::array<Eigen::Vector3d, 4> g;
    for (int a = 1; a < 4; ++a) g[static_cast<size_t>(a)] = Eig(tet.m_Dm_inverse[a - 1]);
    g[0] = -(g[1] + g[2] + g[3]);
    grad_.push_back(g);
    std::array<int, 16> ids;
    for (int a = 0; a < 4; ++a)
      for (int c = 0; c < 4; ++c)
        ids[static_cast<size_t>(4 * a + c)] = A_.BlockId(static_cast<int>(tet.m_n[a] - n0), static_cast<int>(tet.m_n[c] - n0));
    tet_blocks_.push_back(ids);
  }
}

// Corotated LE differential (btDeformableLinearElasticityForce): with h = R·g,
//   K_ac = V·[μ (g_a·g_c) I + μ h_c h_aᵀ + λ h_a h_cᵀ]
// (df_a = −K_ac dx_c). Its damping differential is the same with (μ, λ)·β, and α·m on the
// diagonal. Bullet's damping skips the corotation of nearly flat tets; here it is kept,
// which only matters for the preconditioner's quality, not for the solution.
void StepCholeskyPreconditioner::AddTets(btScalar dt) {
  const double s = dt * dt + dt * terms_.damping_beta;
  const double mu = s * terms_.mu, lambda = s * terms_.lambda;
  for (size_t t = 0; t < grad_.size(); ++t) {
    const btSoftBody::Tetra& tet = body_->m_tetras[static_cast<int>(t)];
    const Mat3d R = Eig(body_->m_tetraScratches[static_cast<int>(t)].m_corotation);
    const double V = tet.m_element_measure;
    const auto& g = grad_[t];
    std::array<Eigen::Vector3d, 4> h;
    for (size_t a = 0; a < 4; ++a) h[a] = R * g[a];
    for (size_t a = 0; a < 4; ++a)
      for (size_t c = a; c < 4; ++c) {
        Mat3d K = (V * lambda) * h[a] * h[c].transpose() + (V * mu) * h[c] * h[a].transpose();
        K.diagonal().array() += V * mu * g[a].dot(g[c]);
        A_.Block(tet_blocks_[t][4 * a + c]) += K;
        if (c != a) A_.Block(tet_blocks_[t][4 * c + a]) += K.transpose();
      }
  }
}

bool StepCholeskyPreconditioner::Prepare(btScalar dt) {
  const int N = A_.NumNodes();
  for (int i = 0; i < N; ++i) held_[static_cast<size_t>(i)] = body_->m_nodes[i].m_im == 0;
  ++age_;
  if (fresh_only_ > 0) --fresh_only_;
  else if (factorizations_ > 0 && held_ == factored_held_ && dt == factored_dt_) return false;
  Refactor(dt);
  return true;
}

void StepCholeskyPreconditioner::KeptFactorResult(bool ok) {
  // Measured: kept factors fail at age 1 on every step of the hanging cloth, never on the
  // tet bodies (which keep them for 3–10 steps). Trying costs up to the budget each time.
  constexpr int kFreshOnlySolves = 16;
  if (!ok && age_ <= 1) fresh_only_ = kFreshOnlySolves;
}

bool StepCholeskyPreconditioner::Refactor(btScalar dt) {
  A_.SetZero();
  const int N = A_.NumNodes();
  const double alpha = terms_.tets ? dt * terms_.damping_alpha : 0.0;
  for (int i = 0; i < N; ++i) {
    const btSoftBody::Node& n = body_->m_nodes[i];
    held_[static_cast<size_t>(i)] = n.m_im == 0;
    if (n.m_im > 0) A_.AddToDiagonal(i, Eigen::Vector3d::Constant((1.0 + alpha) / n.m_im));
  }
  if (terms_.tets) AddTets(dt);
  for (const Contributor* c : contributors_) c->AddToStepMatrix(dt, A_);
  factored_ = A_.Scalar(held_);
  factored_held_ = held_;
  factored_dt_ = dt;
  age_ = 0;
  Factor();
  return ok_;
}

void StepCholeskyPreconditioner::CopyFrom(const StepCholeskyPreconditioner& o) {
  SB_CHECK(o.A_.NumNodes() == A_.NumNodes());
  if (o.factorizations_ == 0) return;
  factored_ = o.factored_;
  factored_held_ = o.factored_held_;
  factored_dt_ = o.factored_dt_;
  age_ = o.age_;
  fresh_only_ = o.fresh_only_;
  Factor();
}

void StepCholeskyPreconditioner::Factor() {
  if (!analysed_) {
    ldlt_.analyzePattern(factored_);
    analysed_ = true;
  }
  ldlt_.factorize(factored_);
  ok_ = ldlt_.info() == Eigen::Success;
  solved_ = false;
  ++factorizations_;
}

void StepCholeskyPreconditioner::operator()(const TVStack& x, TVStack& b) {
  const int N = A_.NumNodes();
  if (!ok_) {
    for (int i = 0; i < x.size(); ++i) b[i] = x[i];
    return;
  }
  for (int i = 0; i < N; ++i) rhs_.segment<3>(3 * i) = Eig(x[i]);
  // Bullet's CG preconditions the same vector twice when it starts from zero (for its
  // tolerance scale, then as the first residual): reuse the solution.
  if (!(solved_ && std::memcmp(rhs_.data(), solved_rhs_.data(), sizeof(double) * rhs_.size()) == 0)) {
    sol_ = ldlt_.solve(rhs_);
    solved_rhs_ = rhs_;
    solved_ = true;
  }
  for (int i = 0; i < N; ++i) b[i] = btVector3(sol_[3 * i], sol_[3 * i + 1], sol_[3 * i + 2]);
}

}  // namespace sb::sim::detail
