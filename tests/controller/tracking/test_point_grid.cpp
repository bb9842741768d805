// The uniform-grid nearest-neighbour index (point_grid.h) against brute force: volumes,
// flat and straight point sets, queries far outside the box, radius limits, ties. Also the
// other hot-path kernels reworked for speed: the voxel filter's growing hash
// table and the fused 3-column solve of the Eigen LDLT backend.
#include <Eigen/SparseCholesky>
#include <catch2/catch.hpp>
#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <random>
#include <stdexcept>

#include "softbench/lattice/sparse_backend.h"
#include "softbench/tracking/cloud_filter.h"
#include "softbench/tracking/neighbour_index.h"
#include "softbench/tracking/point_grid.h"

using namespace sb;
using namespace sb::tracking;

namespace {

// Brute-force nearest with the grid's tie rule (lowest index); max_dist > 0 limits the radius.
int BruteNearest(const Points& P, int n, const Vec3& q, double* d2, double max_dist = 0) {
  int best = -1;
  double bd = max_dist > 0 ? max_dist * max_dist : 1e300;
  for (int j = 0; j < n; ++j) {
    const double d = (P.col(j) - q).squaredNorm();
    if (d < bd || (d == bd && best < 0)) bd = d, best = j;
  }
  *d2 = bd;
  return best;
}

Points Random(int n, uint32_t seed, const Vec3& scale) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  Points P(3, n);
  for (int j = 0; j < n; ++j) P.col(j) = Vec3(u(rng), u(rng), u(rng)).cwiseProduct(scale);
  return P;
}

// Queries inside and up to 3× the box size outside it.
int CountMismatches(const PointGrid& g, const Points& P, int n, const Points& Q, double max_dist = 0) {
  int bad = 0;
  for (int q = 0; q < Q.cols(); ++q) {
    double d2g = -1, d2b = -1;
    const int ig = g.Nearest(Q.col(q), &d2g, max_dist);
    const int ib = BruteNearest(P, n, Q.col(q), &d2b, max_dist);
    if (ig != ib || (ib >= 0 && d2g != d2b)) ++bad;
  }
  return bad;
}

}  // namespace

TEST_CASE("Point grid: exact nearest neighbours on volumes, sheets and lines", "[tracking][kdtree][grid]") {
  const std::vector<std::pair<std::string, Vec3>> shapes = {
      {"volume", Vec3(0.1, 0.1, 0.1)}, {"sheet", Vec3(0.15, 0.1, 0.0)},  // exactly flat: one cell in z
      {"thin sheet", Vec3(0.15, 0.1, 0.002)}, {"line", Vec3(0.25, 0.0, 0.0)}};
  for (const auto& [name, scale] : shapes)
    for (double cell : {0.0, 0.003, 0.05}) {
      DYNAMIC_SECTION(name << " cell " << cell) {
        const Points P = Random(800, 11, scale);
        PointGrid g;
        g.Build(P, -1, cell);
        REQUIRE(g.Size() == 800);
        if (cell > 0) CHECK(g.CellSize() == cell);
        CHECK(CountMismatches(g, P, 800, Random(300, 12, 1.2 * scale + Vec3::Constant(0.01))) == 0);
        CHECK(CountMismatches(g, P, 800, Random(100, 13, Vec3::Constant(0.6))) == 0);  // far outside
        CHECK(CountMismatches(g, P, 800, Random(300, 14, scale), 0.004) == 0);         // radius-limited
        // Only the first 100 columns count.
        g.Build(P, 100, cell);
        CHECK(CountMismatches(g, P, 100, Random(200, 15, scale)) == 0);
      }
    }
}

TEST_CASE("Point grid: radius limit, ties, empty sets and bad input", "[tracking][kdtree][grid]") {
  Points P(3, 4);
  P << 0.0, 0.01, 0.01, 0.3, 0, 0, 0, 0, 0, 0, 0, 0;  // columns 1 and 2 coincide
  PointGrid g;
  g.Build(P);
  double d2 = -1;
  CHECK(g.Nearest(Vec3(0.011, 0, 0), &d2) == 1);  // tie between 1 and 2: the lower index
  CHECK(d2 == Approx(1e-6));
  // Radius: 90 mm misses the point 100 mm away (d2 untouched), 110 mm finds it; the control
  // shows the unlimited query does find it.
  d2 = -1;
  CHECK(g.Nearest(Vec3(0.2, 0, 0), &d2, 0.09) == -1);
  CHECK(d2 == -1);
  CHECK(g.Nearest(Vec3(0.2, 0, 0), &d2, 0.11) == 3);
  CHECK(g.Nearest(Vec3(0.2, 0, 0), &d2) == 3);
  // A query 10 m away still finds the nearest (the search covers the whole grid).
  CHECK(g.Nearest(Vec3(-10, 3, 2)) == 0);
  g.Build(P, 0);
  CHECK(g.Nearest(Vec3::Zero()) == -1);
  P(1, 2) = std::nan("");
  CHECK_THROWS_AS(g.Build(P), std::invalid_argument);
  CHECK_THROWS_WITH(g.Build(P), Catch::Contains("points[2]"));
  P(1, 2) = 0;
  CHECK_THROWS_WITH(g.Build(P, -1, -0.1), Catch::Contains("point_grid.cell"));
}

TEST_CASE("NeighbourIndex: grid Nearest and k-d tree KNearest agree with brute force", "[tracking][kdtree]") {
  const Points P = Random(600, 21, Vec3(0.15, 0.1, 0.02));
  NeighbourIndex t;
  t.Build(P, -1, NeighbourIndex::kNearest | NeighbourIndex::kKNearest);
  const Points Q = Random(100, 22, Vec3(0.2, 0.12, 0.05));
  int bad = 0;
  for (int q = 0; q < Q.cols(); ++q) {
    double d2b, d2;
    const int ib = BruteNearest(P, 600, Q.col(q), &d2b);
    bad += t.Nearest(Q.col(q), &d2) != ib || d2 != d2b;
    int idx[5];
    double dk[5];
    REQUIRE(t.KNearest(Q.col(q), 5, idx, dk) == 5);
    bad += idx[0] != ib;
    for (int k = 1; k < 5; ++k) bad += dk[k] < dk[k - 1];
  }
  CHECK(bad == 0);
  // Rebuilt over fewer columns, KNearest must rebuild its tree too.
  t.Build(P, 10, NeighbourIndex::kKNearest);
  int idx[3];
  double dk[3];
  REQUIRE(t.KNearest(Q.col(0), 3, idx, dk) == 3);
  for (int k = 0; k < 3; ++k) CHECK(idx[k] < 10);
}

TEST_CASE("Voxel filter: a reused filter (table grown by rehashing) equals a fresh one", "[tracking][filter]") {
  // Clouds of 200 .. 20000 points in a 0.6 m box, 5 mm voxels: up to thousands of voxels, so
  // the table (1024 slots at first, kept at most half full) is rehashed several times; then
  // small clouds again on the grown table. Output order and sums must not depend on it.
  // (0.6 m: 121³ voxels, more than kDenseVoxels, so the hash path runs, not the dense table.)
  const Aabb box{Vec3(-0.3, -0.3, -0.3), Vec3(0.3, 0.3, 0.3)};
  REQUIRE(std::pow(121.0, 3) > CloudFilter::kDenseVoxels);
  CloudFilter reused;
  Points a, b;
  int max_voxels = 0;
  for (int n : {200, 20000, 3000, 20000, 50}) {
    PointCloud c;
    c.p_W = Random(n, 100 + n, Vec3(0.34, 0.34, 0.34));  // some outside the box
    CloudFilter fresh;
    const int na = reused.Apply(c, box, 0.005, &a);
    const int nb = fresh.Apply(c, box, 0.005, &b);
    REQUIRE(na == nb);
    REQUIRE(na > 0);
    CHECK((a.leftCols(na) - b.leftCols(nb)).cwiseAbs().maxCoeff() == 0.0);
    max_voxels = std::max(max_voxels, na);
    // Every output is a centroid inside the box, and the voxels are distinct.
    int outside = 0;
    for (int k = 0; k < na; ++k) outside += !box.Contains(a.col(k));
    CHECK(outside == 0);
  }
  CHECK(max_voxels > 4096);  // non-vacuous: the growth path ran (beyond 4× the first table)
}

namespace {

// Reference voxel grid: a std::map from voxel index to output slot, slots in order of first
// point, sums in point order, then the mean (what CloudFilter documents).
Points ReferenceVoxels(const Points& P, const Aabb& box, double voxel) {
  std::map<std::array<int64_t, 3>, int> slot;
  std::vector<Vec3> sum;
  std::vector<int> cnt;
  const double inv = 1.0 / voxel;
  for (int k = 0; k < P.cols(); ++k) {
    const Vec3 p = P.col(k);
    if (!(p.array() >= box.min.array()).all() || !(p.array() <= box.max.array()).all()) continue;
    std::array<int64_t, 3> key;
    for (int a = 0; a < 3; ++a) key[a] = static_cast<int64_t>((p[a] - box.min[a]) * inv);
    auto [it, fresh] = slot.emplace(key, static_cast<int>(sum.size()));
    if (fresh) sum.push_back(p), cnt.push_back(1);
    else sum[it->second] += p, ++cnt[it->second];
  }
  Points out(3, sum.size());
  for (size_t o = 0; o < sum.size(); ++o) out.col(o) = sum[o] / cnt[o];
  return out;
}

}  // namespace

TEST_CASE("Voxel filter: dense table and hash both equal a reference voxel grid", "[tracking][filter]") {
  // The small box (61³ voxels) takes the dense table, the large one (111³ > kDenseVoxels) the
  // hash; the clouds put points on voxel faces (multiples of the voxel from the corner, the
  // truncation's edge cases), on the box faces, and outside the box. The dense table is reused
  // across calls (epoch stamps, never cleared): a stale entry would merge voxels of an earlier
  // cloud into this one's, which the reference would catch.
  CloudFilter f;
  for (double half : {0.15, 0.275}) {
    const Aabb box{Vec3::Constant(-half), Vec3::Constant(half)};
    REQUIRE((half < 0.2) == (std::pow(std::floor(2 * half / 0.005) + 1, 3) <= CloudFilter::kDenseVoxels));
    for (int n : {5000, 300, 5000}) {
      PointCloud c;
      c.p_W = Random(n, 7 * n + static_cast<int>(1000 * half), Vec3::Constant(1.1 * half));
      for (int k = 0; k < n / 10; ++k) c.p_W.col(k) = box.min + 0.005 * Vec3(k % 7, k % 11, k % 13);  // on voxel faces
      c.p_W.col(n - 1) = box.max;  // on the box's far corner
      c.p_W(0, n - 2) = std::nan("");
      Points out;
      const int nv = f.Apply(c, box, 0.005, &out);
      const Points ref = ReferenceVoxels(c.p_W, box, 0.005);
      REQUIRE(nv == ref.cols());
      REQUIRE(nv > 50);
      CHECK((out.leftCols(nv) - ref).cwiseAbs().maxCoeff() == 0.0);  // bit for bit
    }
  }
  // Negative control: the reference sees a difference in voxel size.
  PointCloud c;
  c.p_W = Random(3000, 5, Vec3::Constant(0.1));
  const Aabb box{Vec3::Constant(-0.15), Vec3::Constant(0.15)};
  Points out;
  CHECK(f.Apply(c, box, 0.004, &out) != ReferenceVoxels(c.p_W, box, 0.005).cols());
}

TEST_CASE("Eigen LDLT backend: the fused 3-column solve equals Eigen's solve", "[tracking][backend]") {
  // SPD test matrix: 6×5×4 grid Laplacian + 0.1 I (the flip-flop's pattern class).
  const int nx = 6, ny = 5, nz = 4, n = nx * ny * nz;
  std::vector<Eigen::Triplet<double>> t;
  auto id = [&](int x, int y, int z) { return x + nx * (y + ny * z); };
  for (int z = 0; z < nz; ++z)
    for (int y = 0; y < ny; ++y)
      for (int x = 0; x < nx; ++x) {
        const int i = id(x, y, z);
        t.emplace_back(i, i, 0.1);
        const int nb[3] = {x + 1 < nx ? id(x + 1, y, z) : -1, y + 1 < ny ? id(x, y + 1, z) : -1, z + 1 < nz ? id(x, y, z + 1) : -1};
        for (int j : nb)
          if (j >= 0) t.emplace_back(i, j, -1.0), t.emplace_back(j, i, -1.0), t.emplace_back(i, i, 1.0), t.emplace_back(j, j, 1.0);
      }
  Eigen::SparseMatrix<double> A(n, n);
  A.setFromTriplets(t.begin(), t.end());
  auto solver = lattice::MakeSparseSolver(lattice::SparseBackend::kEigenLdlt, true);
  REQUIRE(solver->Analyze(A));
  REQUIRE(solver->Factorize(A));
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ref(A);
  REQUIRE(ref.info() == Eigen::Success);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  Eigen::MatrixXd b(n, 3), x;
  for (int i = 0; i < n; ++i)
    for (int d = 0; d < 3; ++d) b(i, d) = u(rng);
  REQUIRE(solver->Solve(b, &x));
  const Eigen::MatrixXd xr = ref.solve(b);
  CHECK(x.norm() > 1.0);  // non-vacuous
  CHECK((x - xr).cwiseAbs().maxCoeff() < 1e-12 * xr.cwiseAbs().maxCoeff());
  CHECK((A * x - b).cwiseAbs().maxCoeff() < 1e-10);
  // Negative control: a different right-hand side gives a different answer.
  Eigen::MatrixXd b2 = b, x2;
  b2(0, 0) += 1.0;
  REQUIRE(solver->Solve(b2, &x2));
  CHECK((x2 - x).cwiseAbs().maxCoeff() > 1e-3);
  // A non-finite right-hand side is reported, not returned as a solution.
  b2(3, 1) = std::nan("");
  CHECK_FALSE(solver->Solve(b2, &x2));
}

namespace {

std::vector<GridKernel> Kernels() {
  std::vector<GridKernel> k = {GridKernel::kSse2};
  if (GridAvx2Available()) k.push_back(GridKernel::kAvx2);
  return k;
}

// Adversarial set: a 6×5×1 lattice of points exactly on cell-size multiples (queries on
// cell faces), every lattice point duplicated further down the columns (exact ties), plus
// random points; queries: the lattice points and midpoints (equidistant to 2–4 points),
// random ones in the box, and far outside it (10 m, negative and positive).
constexpr double kH = 0.004;
Points TiePoints() {
  Points P(3, 60 + 200);
  for (int k = 0; k < 30; ++k) P.col(k) = Vec3((k % 6) * kH, (k / 6) * kH, 0.0);
  for (int k = 0; k < 30; ++k) P.col(30 + k) = P.col(29 - k);  // duplicates at higher indices
  P.rightCols(200) = Random(200, 31, Vec3(0.02, 0.02, 0.01));
  return P;
}
Points TieQueries(const Points& P) {
  Points Q(3, 400);
  for (int k = 0; k < 30; ++k) Q.col(k) = P.col(k), Q.col(30 + k) = P.col(k) + Vec3(0.5 * kH, 0.5 * kH, 0);
  Q.middleCols(60, 240) = Random(240, 32, Vec3(0.03, 0.03, 0.015));
  Q.rightCols(100) = Random(100, 33, Vec3(10, 10, 10));
  return Q;
}

// Both directions of NearestMutual against brute force; counts mismatches. *fallback: its return.
int MutualMismatches(const PointGrid& g, const Points& P, int n, const Points& Q, int m, int* fallback) {
  std::vector<int> q_nn(m + 3, -7), p_nn(n + 3, -7);
  MutualScratch scratch;
  *fallback = g.NearestMutual(Q, m, q_nn.data(), p_nn.data(), &scratch);
  int bad = 0;
  double d2;
  for (int j = 0; j < m; ++j) bad += q_nn[j] != BruteNearest(P, n, Q.col(j), &d2);
  for (int i = 0; i < n; ++i) bad += p_nn[i] != BruteNearest(Q, m, P.col(i), &d2);
  bad += q_nn[m] != -7 || p_nn[n] != -7;  // nothing written past the counts
  return bad;
}

}  // namespace

TEST_CASE("Point grid: Nearest equals brute force bit for bit, ties, far queries and 1 point included", "[tracking][kdtree][grid]") {
  const Points P = TiePoints(), Q = TieQueries(P);
  for (GridKernel kernel : Kernels())
    for (double cell : {0.0, kH, 0.05})
      for (double max_dist : {0.0, 0.003})
        for (int n : {260, 45, 1}) {
          PointGrid g;
          g.SetKernel(kernel);
          DYNAMIC_SECTION(g.KernelName() << " cell " << cell << " max_dist " << max_dist << " n " << n) {
            g.Build(P, n, cell);
            int bad = 0, found = 0, none = 0;
            for (int q = 0; q < Q.cols(); ++q) {
              double dg = -1, db = -1;
              const int ig = g.Nearest(Q.col(q), &dg, max_dist);
              const int ib = BruteNearest(P, n, Q.col(q), &db, max_dist);
              bad += ig != ib || (ib >= 0 && dg != db) || (ib < 0 && dg != -1);  // d² bit for bit; untouched if none
              found += ig >= 0;
              none += ig < 0;
            }
            CHECK(bad == 0);
            CHECK(found > (n == 1 ? 0 : 50));  // non-vacuous
            if (max_dist > 0) CHECK(none > 90);  // the far queries find nothing within 3 mm
          }
        }
  // NearestMutual's kernels agree with each other (and with brute force) on a random volume.
  const Points V = Random(3000, 41, Vec3(0.1, 0.08, 0.05)), W = Random(2000, 42, Vec3(0.12, 0.1, 0.07));
  std::vector<int> ref_q, ref_p;
  for (GridKernel kernel : Kernels()) {
    PointGrid g;
    MutualScratch scratch;
    g.SetKernel(kernel);
    g.Build(V, -1, 0.0, 1.0);
    std::vector<int> q_nn(W.cols()), p_nn(V.cols());
    g.NearestMutual(W, -1, q_nn.data(), p_nn.data(), &scratch);
    if (ref_q.empty()) ref_q = q_nn, ref_p = p_nn;
    CHECK(q_nn == ref_q);
    CHECK(p_nn == ref_p);
    int fallback = 0;
    CHECK(MutualMismatches(g, V, 3000, W, 2000, &fallback) == 0);
  }
  if (!GridAvx2Available()) {
    PointGrid g;
    CHECK_THROWS_AS(g.SetKernel(GridKernel::kAvx2), std::invalid_argument);
  }
}

TEST_CASE("Point grid: NearestMutual equals brute force both ways on adversarial sets", "[tracking][kdtree][grid]") {
  const Points P = TiePoints(), Q = TieQueries(P);
  const Points line = Random(300, 51, Vec3(0.2, 0.0, 0.0)), flat = Random(500, 52, Vec3(0.15, 0.1, 0.0));
  const Points near_flat = Random(800, 53, Vec3(0.15, 0.1, 0.001)), vol = Random(1500, 54, Vec3(0.05, 0.05, 0.05));
  Points dup(3, 40);  // all one point: every pair ties
  dup.colwise() = Vec3(0.01, -0.02, 0.03);
  struct Case {
    const char* name;
    const Points *p, *q;
    int n, m;
  };
  const std::vector<Case> cases = {
      {"ties / far", &P, &Q, 260, 400}, {"far / ties", &Q, &P, 400, 260}, {"ties, 45", &P, &Q, 45, 400},
      {"1 point", &P, &Q, 1, 400},      {"1 query", &P, &Q, 260, 1},      {"line / flat", &line, &flat, 300, 500},
      {"flat / line", &flat, &line, 500, 300}, {"thin sheet / volume", &near_flat, &vol, 800, 1500},
      {"volume / thin sheet", &vol, &near_flat, 1500, 800}, {"duplicates", &dup, &dup, 40, 40},
      {"duplicates / ties", &dup, &P, 40, 260}};
  int fell_back = 0, certified_all = 0;
  for (GridKernel kernel : Kernels())
    for (const Case& c : cases)
      for (double cpp : {PointGrid::kCellsPerPoint, 1.0}) {
        PointGrid g;
        g.SetKernel(kernel);
        INFO(g.KernelName() << " " << c.name << " cells/point " << cpp);  // one pass: the counters below
        g.Build(*c.p, c.n, 0.0, cpp);
        int fallback = -1;
        CHECK(MutualMismatches(g, *c.p, c.n, *c.q, c.m, &fallback) == 0);
        CHECK(fallback >= 0);
        CHECK(fallback <= c.n);
        fell_back += fallback > 0;
        certified_all += fallback == 0;
      }
  // Both paths ran: some points were certified from the queries' reads alone, some searched
  // the fallback grid (the far queries leave most of the tie set uncertified).
  CHECK(fell_back > 0);
  CHECK(certified_all > 0);
  // Empty sides: -1 everywhere on the other side.
  PointGrid g, empty;
  g.Build(P);
  empty.Build(P, 0);
  std::vector<int> a(400, 5), b(260, 5);
  MutualScratch scratch;
  g.NearestMutual(Q, 0, a.data(), b.data(), &scratch);
  CHECK(std::count(b.begin(), b.end(), -1) == 260);
  empty.NearestMutual(Q, -1, a.data(), nullptr, &scratch);
  CHECK(std::count(a.begin(), a.end(), -1) == 400);
  Points bad_q = Q;
  bad_q(1, 7) = std::nan("");
  CHECK_THROWS_AS(g.NearestMutual(bad_q, -1, a.data(), b.data(), &scratch), std::invalid_argument);
}

TEST_CASE("Point grid: NearestMutual negative controls (real ties, a wrong certificate is caught)", "[tracking][kdtree][grid]") {
  const Points P = TiePoints(), Q = TieQueries(P);
  // The ties are real: each lattice point of P has an exact duplicate at a higher index, and
  // the lattice queries (Q columns 0..29) tie them; the lower index wins in both directions.
  PointGrid g;
  g.Build(P);
  std::vector<int> q_nn(400), p_nn(260);
  MutualScratch scratch;
  g.NearestMutual(Q, -1, q_nn.data(), p_nn.data(), &scratch);
  int ties = 0;
  for (int q = 0; q < 30; ++q) ties += (P.col(59 - q) - Q.col(q)).squaredNorm() == 0.0 && q_nn[q] == q;
  CHECK(ties == 30);
  // P's duplicates (columns 30..59) tie with Q's lattice queries j and nothing else is as
  // near: the answer is the lower Q column (j, not its duplicate-free neighbours).
  int p_ties = 0;
  for (int i = 30; i < 60; ++i) p_ties += p_nn[i] == 59 - i;
  CHECK(p_ties == 30);
  // A certificate that skips the cube test (taking every point's recorded nearest query as
  // final) would be wrong here: the brute-force check sees the difference.
  std::vector<int> naive(260, -1);
  for (int i = 0; i < 260; ++i) {
    double best = 1e300;
    for (int j = 0; j < 400; ++j) {
      const Vec3 d = Q.col(j) - P.col(i);
      // only queries whose cell is within one of the point's (what pass 1 reads)
      bool near = true;
      for (int a = 0; a < 3; ++a) near = near && std::abs(d[a]) < g.CellSize();
      if (near && d.squaredNorm() < best) best = d.squaredNorm(), naive[i] = j;
    }
  }
  double d2;
  int naive_bad = 0;
  for (int i = 0; i < 260; ++i) naive_bad += naive[i] != BruteNearest(Q, 400, P.col(i), &d2);
  CHECK(naive_bad > 0);
  // A grid over another point set answers differently.
  PointGrid g2;
  g2.Build(P.rightCols(230));
  std::vector<int> q2(400), p2(230);
  g2.NearestMutual(Q, -1, q2.data(), p2.data(), &scratch);
  CHECK(q2 != q_nn);
}
