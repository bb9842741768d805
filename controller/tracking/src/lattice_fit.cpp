#include "softbench/tracking/lattice_fit.h"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "softbench/common/check.h"
#include "softbench/common/sse2.h"
#include "softbench/lattice/rotation_fit.h"

namespace sb::tracking {
namespace {

using sse2::Load2;
using sse2::Store2;
using sse2::V2;

double MsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

const char* ToString(TrackingSystem s) { return s == TrackingSystem::kPaper ? "paper" : "symmetric"; }

const char* ToString(FitStatus s) {
  switch (s) {
    case FitStatus::kConverged: return "converged";
    case FitStatus::kNotConverged: return "not_converged";
    case FitStatus::kSolveFailed: return "solve_failed";
  }
  return "unknown";
}

TrackingSystem ParseTrackingSystem(const std::string& name, const std::string& field) {
  if (name == "paper") return TrackingSystem::kPaper;
  if (name == "symmetric") return TrackingSystem::kSymmetric;
  InvalidArgument(field, name, "must be paper or symmetric");
}

void LatticeFitOptions::Validate(const std::string& prefix) const {
  if (system != TrackingSystem::kPaper && system != TrackingSystem::kSymmetric)
    InvalidArgument(prefix + ".system", static_cast<int>(system), "must be paper or symmetric");
  if (!(gamma_matched > 0) || !std::isfinite(gamma_matched))
    InvalidArgument(prefix + ".gamma_matched", gamma_matched, "must be finite and > 0");
  if (!(gamma_other > 0) || !std::isfinite(gamma_other))
    InvalidArgument(prefix + ".gamma_other", gamma_other, "must be finite and > 0");
  if (!(data_weight > 0) || !std::isfinite(data_weight))
    InvalidArgument(prefix + ".data_weight", data_weight, "must be finite and > 0");
  if (max_iterations < 1) InvalidArgument(prefix + ".max_iterations", max_iterations, "must be >= 1");
  if (anderson_depth < 0 || anderson_depth > 20)
    InvalidArgument(prefix + ".anderson_depth", anderson_depth, "must be in [0, 20] (0 = off)");
  if (!(tolerance > 0) || !std::isfinite(tolerance)) InvalidArgument(prefix + ".tolerance", tolerance, "must be finite and > 0 [m]");
  if (!(energy_tolerance >= 0) || !std::isfinite(energy_tolerance))
    InvalidArgument(prefix + ".energy_tolerance", energy_tolerance, "must be finite and >= 0 (0 = off)");
  if (system == TrackingSystem::kPaper && lattice::IsCholesky(backend))
    InvalidArgument(prefix + ".backend", ToString(backend), "a Cholesky backend needs " + prefix + ".system = symmetric");
}

LatticeFitter::LatticeFitter(const lattice::LatticeModel& model, const LatticeFitOptions& options)
    : model_(&model), options_(options) {
  options_.Validate();
  const bool sym = options_.system == TrackingSystem::kSymmetric;
  SparseBackend b = options_.backend;
  // Measured (tracking_bench, 135–1536 nodes): Eigen LDLT has the cheapest factorisation for
  // the symmetric system (CHOLMOD solves faster but factors slower, a wash at 5–20 iterations);
  // KLU factors the paper's non-symmetric system 1.3–2× faster than SparseLU.
  if (b == SparseBackend::kAuto) b = sym ? SparseBackend::kEigenLdlt : SparseBackend::kKlu;
  solver_ = lattice::MakeSparseSolver(b, sym, "fit.backend");

  const int nl = model.NumNodes();
  // A_ has the pattern of L (which already holds the tet edges and the diagonal); BᵀB only
  // couples nodes of one tet, i.e. tet edges, so it adds no fill.
  A_ = model.Laplacian();
  A_.makeCompressed();
  auto pos = [&](int r, int c) {
    const int* inner = A_.innerIndexPtr();
    const int b0 = A_.outerIndexPtr()[c], b1 = A_.outerIndexPtr()[c + 1];
    const int* it = std::lower_bound(inner + b0, inner + b1, r);
    SB_CHECK(it != inner + b1 && *it == r);
    return static_cast<int>(it - inner);
  };
  const auto& off = model.NeighbourOffsets();
  const auto& idx = model.NeighbourIndices();
  edge_pos_.resize(idx.size());
  diag_pos_.resize(nl);
  for (int i = 0; i < nl; ++i) {
    diag_pos_[i] = pos(i, i);
    for (int e = off[i]; e < off[i + 1]; ++e) edge_pos_[e] = pos(i, idx[e]);
  }
  tet_pos_.resize(model.NumTets());
  for (int t = 0; t < model.NumTets(); ++t)
    for (int a = 0; a < 4; ++a)
      for (int c = 0; c < 4; ++c) tet_pos_[t][4 * a + c] = pos(model.Tets()(a, t), model.Tets()(c, t));
  gamma_.resize(nl);
  tet_matched_.resize(model.NumTets());
  // Rest edges, pre-weighted: the rotation fit, the energy and the right-hand side use them.
  const auto& w = model.NeighbourWeights();
  const Points& su = model.RestNodes();
  rest_edge_.resize(3, idx.size());
  rest_sq_.assign(nl, 0.0);
  for (int i = 0; i < nl; ++i)
    for (int e = off[i]; e < off[i + 1]; ++e) {
      rest_edge_.col(e) = 0.5 * w[e] * (su.col(i) - su.col(idx[e]));
      rest_sq_[i] += 0.5 * w[e] * (su.col(i) - su.col(idx[e])).squaredNorm();
    }
  // Per CSR edge e = (i, j): the rest edge of the reverse entry (j, i), for the scatter.
  scat_re_.resize(3, idx.size());
  for (int i = 0; i < nl; ++i)
    for (int e = off[i]; e < off[i + 1]; ++e) {
      const int j = idx[e];
      const int* it = std::lower_bound(idx.data() + off[j], idx.data() + off[j + 1], i);
      SB_CHECK(it != idx.data() + off[j + 1] && *it == i);
      scat_re_.col(e) = rest_edge_.col(it - idx.data());
    }
  scat_gre_.resize(3, idx.size());
  own_.resize(3, nl);
  rest_edge_sum_.setZero(3, nl);
  for (int i = 0; i < nl; ++i)
    for (int e = off[i]; e < off[i + 1]; ++e) rest_edge_sum_.col(i) += rest_edge_.col(e);
  // Connected components of the neighbour graph (BFS).
  component_.assign(nl, -1);
  std::vector<int> queue;
  for (int i0 = 0; i0 < nl; ++i0) {
    if (component_[i0] >= 0) continue;
    queue.assign(1, i0);
    component_[i0] = num_components_;
    for (size_t q = 0; q < queue.size(); ++q)
      for (int e = off[queue[q]]; e < off[queue[q] + 1]; ++e)
        if (component_[idx[e]] < 0) {
          component_[idx[e]] = num_components_;
          queue.push_back(idx[e]);
        }
    ++num_components_;
  }
  anchored_.resize(num_components_);
  Analyze();
}

LatticeFitter::~LatticeFitter() = default;

void LatticeFitter::SetKnownNodes(const std::vector<int>& nodes) {
  if (nodes == known_ && analyzed_) return;
  const int nl = model_->NumNodes();
  std::vector<char> seen(nl, 0);
  for (size_t k = 0; k < nodes.size(); ++k) {
    const int n = nodes[k];
    if (n < 0 || n >= nl)
      InvalidArgument("known_nodes[" + std::to_string(k) + "]", n, "must be in [0, " + std::to_string(nl) + ")");
    if (seen[n]) InvalidArgument("known_nodes[" + std::to_string(k) + "]", n, "duplicate node");
    seen[n] = 1;
  }
  known_ = nodes;
  Analyze();
}

void LatticeFitter::Analyze() {
  elim_.Analyze(A_, known_);
  const int nf = elim_.NumFree();
  rhs_.resize(nf, 3);
  x_.resize(nf, 3);
  rhs_known_.resize(nf, 3);
  analyzed_ = nf == 0 || solver_->Analyze(elim_.FreeBlock());
}

double LatticeFitter::Rotations(const Points& s, bool warm, bool energy, lattice::Rotations* R) {
  const lattice::LatticeModel& m = *model_;
  const int nl = m.NumNodes();
  if (static_cast<int>(R->size()) != nl) {
    R->assign(nl, Mat3::Identity());
    warm = false;
  }
  const auto& off = m.NeighbourOffsets();
  const auto& idx = m.NeighbourIndices();
  const auto& w = m.NeighbourWeights();
  nb_.setZero(3, nl);
  double* nb = nb_.data();
  // F_i = Σ_j w_ij e_ij e^uᵀ_ij (here with the w/2-weighted rest edges: same rotation),
  // e_ij = s_i − s_j split as s_i (Σ_j e^u_ij)ᵀ − Σ_j s_j e^uᵀ_ij: one outer product per
  // edge, no difference vector (equal up to round-off). The edge lengths ‖e_ij‖² only feed
  // the energy, so they are summed only when it is asked for.
  auto covariance = [&](int i, Mat3* F, double* sq_out) {
    const Vec3 si = s.col(i);
    // Σ_j s_j e^uᵀ_ij, nine accumulators in registers, in SSE2 pairs: (g_r0, g_r1) for each
    // row r, (g02, g12) and g22 alone. Each entry still sums s_j[r] · e^u[c] over the edges in
    // order (as an array GCC kept them in memory: nine store -> load round trips per edge).
    V2 a0 = {0, 0}, a1 = {0, 0}, a2 = {0, 0}, a3 = {0, 0};
    double g22 = 0;
    const double* sd = s.data();
    const double* red = rest_edge_.data();
    for (int e = off[i]; e < off[i + 1]; ++e) {
      const double* sj = sd + 3 * idx[e];
      const double* re = red + 3 * e;
      const V2 re01 = Load2(re);
      a0 += sj[0] * re01, a1 += sj[1] * re01, a2 += sj[2] * re01;
      a3 += Load2(sj) * re[2], g22 += sj[2] * re[2];
    }
    const double g00 = a0[0], g01 = a0[1], g10 = a1[0], g11 = a1[1], g20 = a2[0], g21 = a2[1], g02 = a3[0], g12 = a3[1];
    double sq = 0.0;
    if (energy)
      for (int e = off[i]; e < off[i + 1]; ++e) sq += 0.5 * w[e] * (si - s.col(idx[e])).squaredNorm();
    const double* rs = rest_edge_sum_.col(i).data();
    const double g[9] = {g00, g01, g02, g10, g11, g12, g20, g21, g22};  // row-major
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) (*F)(r, c) = si[r] * rs[c] - g[3 * r + c];
    *sq_out = sq;
  };
  const bool refine = options_.fast_rotations && warm;
  double E = 0.0;
  for (int i0 = 0; i0 < nl; i0 += 2) {
    const int n = std::min(2, nl - i0);  // nodes i0 (and i0 + 1) together
    Mat3 F[2];
    double sq[2];
    bool finite[2], done[2] = {false, false};
    for (int l = 0; l < n; ++l) covariance(i0 + l, &F[l], &sq[l]), finite[l] = F[l].allFinite();
    // Non-finite F: R_i is kept (and the solve's finiteness check reports the cause).
    if (refine && n == 2 && finite[0] && finite[1]) {
      lattice::RefineRotationPair(F[0], F[1], &(*R)[i0], &(*R)[i0 + 1], done);
      for (int l = 0; l < 2; ++l)
        if (!done[l]) (*R)[i0 + l] = lattice::PolarRotationNewton(F[l]);
    } else {
      for (int l = 0; l < n; ++l) {
        if (!finite[l]) continue;
        Mat3& Ri = (*R)[i0 + l];
        if (!options_.fast_rotations) Ri = lattice::PolarRotation(F[l]);
        else if (!(refine && lattice::RefineRotation(F[l], &Ri))) Ri = lattice::PolarRotationNewton(F[l]);
      }
    }
    for (int l = 0; l < n; ++l) {
      const int i = i0 + l;
      const Mat3& Ri = (*R)[i];
      // Σ_j (w/2)‖e − R e^u‖² = Σ (w/2)‖e‖² + Σ (w/2)‖e^u‖² − tr(Rᵀ F_i), F_i with full w.
      if (energy && finite[l]) E += gamma_[i] * (sq[l] + rest_sq_[i] - 2.0 * (Ri.cwiseProduct(F[l])).sum());
      // The next right-hand side's rotated rest edges, scattered while R_i is at hand: node
      // j's b_j needs R_i γ_i e^u_ji for every neighbour i. The CSR rows are sorted, so every
      // b_j still sums its neighbours in ascending order: the same sums, bit for bit, as the
      // per-row gather this replaces (which re-read 9 entries of R_i per edge).
      const double* Rc = Ri.data();  // column-major
      // R_i copied to registers: through the pointer GCC reloaded it after every store to b
      // (which might alias it).
      // Rows 0, 1 in an SSE2 pair, row 2 alone; per entry the same sum as written out.
      const V2 q01 = Load2(Rc), q34 = Load2(Rc + 3), q67 = Load2(Rc + 6);
      const double q2 = Rc[2], q5 = Rc[5], q8 = Rc[8];
      const double* sg = scat_gre_.data();
      for (int e = off[i]; e < off[i + 1]; ++e) {
        const double r0 = sg[3 * e], r1 = sg[3 * e + 1], r2 = sg[3 * e + 2];
        double* b = nb + 3 * idx[e];
        Store2(b, Load2(b) + (q01 * r0 + q34 * r1 + q67 * r2));
        b[2] += q2 * r0 + q5 * r1 + q8 * r2;
      }
      const double* rsum = rest_edge_sum_.col(i).data();  // own_ = R_i rest_edge_sum_ (unrolled: Eigen made a call)
      double* ow = own_.col(i).data();
      ow[0] = Rc[0] * rsum[0] + Rc[3] * rsum[1] + Rc[6] * rsum[2];
      ow[1] = Rc[1] * rsum[0] + Rc[4] * rsum[1] + Rc[7] * rsum[2];
      ow[2] = Rc[2] * rsum[0] + Rc[5] * rsum[1] + Rc[8] * rsum[2];
    }
  }
  return E;
}

double LatticeFitter::DataEnergy(const std::vector<int>& matched, const Points& targets, const Points& s) const {
  double E = 0.0;
  for (size_t a = 0; a < matched.size(); ++a) {
    const lattice::PointBinding& b = model_->Bindings()[matched[a]];
    Vec3 p = -targets.col(a);
    for (int r = 0; r < 4; ++r) p += b.bary(r) * s.col(b.nodes(r));
    E += p.squaredNorm();
  }
  return options_.data_weight * E;
}

LatticeFitResult LatticeFitter::Fit(const std::vector<int>& matched, const Points& targets,
                                    const Points& known_positions, Points* s, lattice::Rotations* R) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  const lattice::LatticeModel& m = *model_;
  const int nl = m.NumNodes(), nk = static_cast<int>(known_.size()), nf = elim_.NumFree();
  const std::vector<int>& free_nodes = elim_.Free();
  const int na = static_cast<int>(matched.size());
  SB_CHECK(s && R && s->cols() == nl);
  SB_CHECK(targets.cols() >= na);
  if (known_positions.cols() != nk)
    InvalidArgument("fit.known_positions.cols", known_positions.cols(), "must equal the known node count " + std::to_string(nk));
  LatticeFitResult res;
  if (!analyzed_) {
    res.status = FitStatus::kSolveFailed;
    return res;
  }
  const bool sym = options_.system == TrackingSystem::kSymmetric;
  const double lam = options_.data_weight;
  // Every component needs a matched point or a known node, else the system is singular (a
  // factorisation may still "succeed" on the rounding-level pivot, so check structurally).
  std::fill(anchored_.begin(), anchored_.end(), 0);
  for (int a = 0; a < na; ++a) anchored_[component_[m.Bindings()[matched[a]].nodes(0)]] = 1;
  for (int k : known_) anchored_[component_[k]] = 1;
  if (std::find(anchored_.begin(), anchored_.end(), 0) != anchored_.end()) {
    res.status = FitStatus::kSolveFailed;
    return res;
  }

  // Γ from the tets that hold matched points.
  std::fill(tet_matched_.begin(), tet_matched_.end(), 0);
  for (int a = 0; a < na; ++a) tet_matched_[m.Bindings()[matched[a]].tet] = 1;
  std::fill(gamma_.begin(), gamma_.end(), options_.gamma_other);
  for (int t = 0; t < m.NumTets(); ++t)
    if (tet_matched_[t])
      for (int k = 0; k < 4; ++k) gamma_[m.Tets()(k, t)] = options_.gamma_matched;
  // Scattered rest edges γ_i e^u_ji (see Rotations); the paper system's b has no γ_j inside
  // (its 1.0 · e^u is exact, so the plain edge).
  const auto& off = m.NeighbourOffsets();
  const auto& idx = m.NeighbourIndices();
  const auto& w = m.NeighbourWeights();
  if (sym)
    for (int i = 0; i < nl; ++i)
      for (int e = off[i]; e < off[i + 1]; ++e) scat_gre_.col(e) = gamma_[i] * scat_re_.col(e);
  else
    scat_gre_ = scat_re_;

  // Assemble A = Γ L (+ symmetric variant) + λ BᵀB into the fixed pattern.
  double* Av = A_.valuePtr();
  std::fill(Av, Av + A_.nonZeros(), 0.0);
  for (int i = 0; i < nl; ++i)
    for (int e = off[i]; e < off[i + 1]; ++e) {
      const double we = sym ? 0.5 * w[e] * (gamma_[i] + gamma_[idx[e]]) : gamma_[i] * w[e];
      Av[edge_pos_[e]] -= we;
      Av[diag_pos_[i]] += we;
    }
  data_rhs_.setZero(3, nl);
  for (int a = 0; a < na; ++a) {
    const lattice::PointBinding& b = m.Bindings()[matched[a]];
    const auto& tp = tet_pos_[b.tet];
    for (int r = 0; r < 4; ++r) {
      for (int c = 0; c < 4; ++c) Av[tp[4 * r + c]] += lam * b.bary(r) * b.bary(c);
      data_rhs_.col(b.nodes(r)) += lam * b.bary(r) * targets.col(a);
    }
  }
  // Known nodes: write them into s, move their columns to the right-hand side.
  for (int k = 0; k < nk; ++k) s->col(known_[k]) = known_positions.col(k);
  elim_.FixedRhs(A_, known_positions, &rhs_known_);
  if (nf > 0 && !solver_->Factorize(elim_.FreeBlock(A_))) {
    res.status = FitStatus::kSolveFailed;
    res.factor_ms = MsSince(t0);
    return res;
  }
  const auto t1 = Clock::now();
  res.factor_ms = std::chrono::duration<double, std::milli>(t1 - t0).count();

  // Flip-flop: rotations of the current s, then the linear solve.
  s_new_ = *s;
  const bool warm = options_.warm_rotations && static_cast<int>(R->size()) == nl;
  if (warm)  // one Newton–Schulz step keeps the carried-over rotations orthonormal
    for (Mat3& Ri : *R) Ri = 0.5 * Ri * (3.0 * Mat3::Identity() - Ri.transpose() * Ri);
  // The data energy is only needed per iteration for the relative-energy stop and the
  // Anderson safeguard; otherwise once, for the reported E at the returned s.
  const int depth = sym ? options_.anderson_depth : 0;  // the paper system has no energy to guard
  const bool energy_stop = options_.energy_tolerance > 0;
  const bool need_e = energy_stop || depth > 0;
  const bool warm_it = options_.fast_rotations && options_.warm_rotations;
  double E = Rotations(s_new_, warm, need_e || nf == 0, R) + (need_e ? DataEnergy(matched, targets, s_new_) : 0.0);
  if (depth > 0) {
    anderson_.Start(3 * nf, depth);
    aa_g_.resize(3 * nf);
    aa_f_.resize(3 * nf);
  }
  double prev_change = -1.0, prev_ratio = 0.0;
  res.status = FitStatus::kNotConverged;
  for (int it = 0; it < options_.max_iterations && nf > 0; ++it) {
    for (int a = 0; a < nf; ++a) {
      const int i = free_nodes[a];
      // b_i = Σ_j (w_ij/2)(γ_i R_i + γ_j R_j) e^u_ij (symmetric), γ_i Σ_j (w_ij/2)(R_i + R_j) e^u_ij
      // (paper); both parts were formed by Rotations (nb_: the R_j terms, own_: R_i Σ_j e^u_ij).
      const double* nb = nb_.col(i).data();
      const double* own = own_.col(i).data();
      const double* dr = data_rhs_.col(i).data();
      const double gi = gamma_[i];
      for (int d = 0; d < 3; ++d) {
        const double bi = sym ? gi * own[d] + nb[d] : gi * (own[d] + nb[d]);
        rhs_(a, d) = (bi + dr[d]) + rhs_known_(a, d);
      }
    }
    if (!solver_->Solve(rhs_, &x_)) {
      res.status = FitStatus::kSolveFailed;
      res.iterate_ms = MsSince(t1);
      return res;  // *s untouched except for the known columns (finite, given)
    }
    // x_ = g(s): the plain flip-flop step; its length is the fixed-point residual.
    double change2 = 0.0;
    for (int a = 0; a < nf; ++a) change2 = std::max(change2, (x_.row(a).transpose() - s_new_.col(free_nodes[a])).squaredNorm());
    res.iterations = it + 1;
    res.last_change = std::sqrt(change2);
    // Distance to the fixed point: the flip-flop contracts linearly, so with the step ratio
    // ρ = c_k / c_{k−1} the remaining steps sum to ≤ c_k ρ / (1 − ρ) (a geometric series;
    // ρ taken as the larger of the last two ratios, never below the step itself). The first
    // iteration has no ratio: its step alone (ρ ≤ 1/2 assumed). Not contracting: unknown.
    const double ratio = prev_change > 0.0 ? res.last_change / prev_change : -1.0;
    double remaining = res.last_change;
    if (ratio >= 0.0) {
      const double rho = std::max(ratio, prev_ratio);
      remaining = rho < 1.0 ? res.last_change * std::max(1.0, rho / (1.0 - rho)) : std::numeric_limits<double>::infinity();
    }
    prev_ratio = std::max(ratio, 0.0);
    prev_change = res.last_change;
    res.remaining = remaining;
    const bool small = remaining < options_.tolerance;
    const double E_prev = E;
    bool accelerated = false;
    if (depth > 0 && !small) {
      // Anderson acceleration (anderson.h), guarded by the energy: a step that does not lower
      // E is replaced by the plain step (which never raises it) and the history restarts.
      for (int a = 0; a < nf; ++a)
        for (int d = 0; d < 3; ++d) {
          const double g = x_(a, d);
          aa_g_(3 * a + d) = g, aa_f_(3 * a + d) = g - s_new_(d, free_nodes[a]);
        }
      if (anderson_.Extrapolate(aa_g_, aa_f_, &aa_x_)) {
        for (int a = 0; a < nf; ++a) s_new_.col(free_nodes[a]) = aa_x_.segment<3>(3 * a);
        E = Rotations(s_new_, warm_it, true, R) + DataEnergy(matched, targets, s_new_);
        accelerated = E < E_prev;
        if (!accelerated) anderson_.Restart();
      }
    }
    if (!accelerated) {
      for (int a = 0; a < nf; ++a) s_new_.col(free_nodes[a]) = x_.row(a).transpose();
      // Without the energy stop or Anderson, E is only reported: summed on the last iteration.
      const bool last = small || it + 1 == options_.max_iterations;
      E = Rotations(s_new_, warm_it, need_e || last, R) + (need_e ? DataEnergy(matched, targets, s_new_) : 0.0);
    }
    if (small) {
      res.status = FitStatus::kConverged;
      break;
    }
    if (energy_stop && E_prev - E <= options_.energy_tolerance * E_prev) {
      res.status = FitStatus::kConverged;
      res.energy_stop = true;
      break;
    }
  }
  res.energy = need_e ? E : E + DataEnergy(matched, targets, s_new_);
  if (nf == 0) res.status = FitStatus::kConverged;
  *s = s_new_;
  res.iterate_ms = MsSince(t1);
  return res;
}

}  // namespace sb::tracking
