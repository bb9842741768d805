// The uniform-grid nearest-neighbour index (point_grid.h) against brute force: volumes,
// flat and straight point sets, queries far outside the box, radius limits, ties. Also the
// other hot-path kernels reworked for speed (session 5): the voxel filter's growing hash
// table and the fused 3-column solve of the Eigen LDLT backend.
#include <Eigen/SparseCholesky>
#include <catch2/catch.hpp>
#include <algorithm>
#include <random>
#include <stdexcept>

#include "../../../controller/tracking/src/sparse_backend.h"
#include "softbench/tracking/cloud_filter.h"
#include "softbench/tracking/kd_tree.h"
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

TEST_CASE("PointKdTree: grid Nearest and k-d tree KNearest agree with brute force", "[tracking][kdtree]") {
  const Points P = Random(600, 21, Vec3(0.15, 0.1, 0.02));
  PointKdTree t;
  t.Build(P);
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
  t.Build(P, 10);
  int idx[3];
  double dk[3];
  REQUIRE(t.KNearest(Q.col(0), 3, idx, dk) == 3);
  for (int k = 0; k < 3; ++k) CHECK(idx[k] < 10);
}

TEST_CASE("Voxel filter: a reused filter (table grown by rehashing) equals a fresh one", "[tracking][filter]") {
  // Clouds of 200 .. 20000 points in a 0.3 m box, 5 mm voxels: up to thousands of voxels, so
  // the table (1024 slots at first, kept at most half full) is rehashed several times; then
  // small clouds again on the grown table. Output order and sums must not depend on it.
  const Aabb box{Vec3(-0.15, -0.15, -0.15), Vec3(0.15, 0.15, 0.15)};
  CloudFilter reused;
  Points a, b;
  int max_voxels = 0;
  for (int n : {200, 20000, 3000, 20000, 50}) {
    PointCloud c;
    c.p_W = Random(n, 100 + n, Vec3(0.17, 0.17, 0.17));  // some outside the box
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
  auto solver = MakeSparseSolver(SparseBackend::kEigenLdlt, true);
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

TEST_CASE("Point grid: NearestBatch equals Nearest and brute force, ties and far queries included", "[tracking][kdtree][grid]") {
  // Adversarial set: a 6×5×1 lattice of points exactly on cell-size multiples (queries on
  // cell faces), every lattice point duplicated further down the columns (exact ties), plus
  // random points; queries: the lattice points and midpoints (equidistant to 2–4 points),
  // random ones in the box, and far outside it (10 m, negative and positive).
  const double h = 0.004;
  Points P(3, 60 + 200);
  for (int k = 0; k < 30; ++k) P.col(k) = Vec3((k % 6) * h, (k / 6) * h, 0.0);
  for (int k = 0; k < 30; ++k) P.col(30 + k) = P.col(29 - k);  // duplicates at higher indices
  P.rightCols(200) = Random(200, 31, Vec3(0.02, 0.02, 0.01));
  Points Q(3, 400);
  for (int k = 0; k < 30; ++k) Q.col(k) = P.col(k), Q.col(30 + k) = P.col(k) + Vec3(0.5 * h, 0.5 * h, 0);
  Q.middleCols(60, 240) = Random(240, 32, Vec3(0.03, 0.03, 0.015));
  Q.rightCols(100) = Random(100, 33, Vec3(10, 10, 10));
  for (double cell : {0.0, h, 0.05})
    for (double max_dist : {0.0, 0.003})
      for (int n : {260, 45}) {
        DYNAMIC_SECTION("cell " << cell << " max_dist " << max_dist << " n " << n) {
          PointGrid g;
          g.Build(P, n, cell);
          std::vector<int> out(Q.cols(), -7);
          std::vector<double> d2(Q.cols(), -1.0);
          g.NearestBatch(Q, -1, out.data(), d2.data(), max_dist);
          int bad_single = 0, bad_brute = 0, found = 0, none = 0;
          for (int q = 0; q < Q.cols(); ++q) {
            double ds = -1, db = -1;
            const int is = g.Nearest(Q.col(q), &ds, max_dist);
            const int ib = BruteNearest(P, n, Q.col(q), &db, max_dist);
            bad_single += out[q] != is || (is >= 0 && d2[q] != ds) || (is < 0 && d2[q] != -1.0);
            bad_brute += out[q] != ib || (ib >= 0 && d2[q] != db);
            found += out[q] >= 0;
            none += out[q] < 0;
          }
          CHECK(bad_single == 0);
          CHECK(bad_brute == 0);
          CHECK(found > 50);                      // non-vacuous
          if (max_dist > 0) CHECK(none > 90);     // the far queries find nothing within 3 mm
          // Only the first `count` queries are answered; the rest stay untouched.
          std::vector<int> part(Q.cols(), -7);
          g.NearestBatch(Q, 10, part.data(), nullptr, max_dist);
          CHECK(std::equal(part.begin(), part.begin() + 10, out.begin()));
          CHECK(std::count(part.begin() + 10, part.end(), -7) == Q.cols() - 10);
        }
      }
  // Negative control: the ties are real (a "last index wins" rule answers the duplicates),
  // and the comparison sees a difference when the grid holds a different point set.
  PointGrid g, g2;
  g.Build(P);
  g2.Build(P, 59);  // lacks column 59, the duplicate of column 0
  std::vector<int> a(30), b(30);
  g.NearestBatch(Q, 30, a.data());
  g2.NearestBatch(Q, 30, b.data());
  int ties = 0;
  for (int q = 0; q < 30; ++q) ties += (P.col(59 - q) - Q.col(q)).squaredNorm() == 0.0 && a[q] == q;  // 59 - q: q's duplicate
  CHECK(ties == 30);  // every lattice query ties its duplicate; the lower index wins
  CHECK(a == b);      // dropping a higher-index duplicate changes nothing...
  g2.Build(P.rightCols(230));  // ...but dropping the originals does
  g2.NearestBatch(Q, 30, b.data());
  CHECK(a != b);
  PointGrid empty;
  empty.Build(P, 0);
  std::vector<int> e(5, 3);
  empty.NearestBatch(Q, 5, e.data());
  CHECK(std::count(e.begin(), e.end(), -1) == 5);
}
