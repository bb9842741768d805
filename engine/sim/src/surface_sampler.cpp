#include "softbench/sim/surface_sampler.h"

#include <algorithm>
#include <cmath>

#include "softbench/common/check.h"

namespace sb::sim {
namespace {

// splitmix64: tiny, fast, and fully specified, so samples are identical on every platform
// (std::uniform_real_distribution is not specified bit-for-bit across standard libraries).
struct SplitMix64 {
  std::uint64_t s;
  std::uint64_t Next() {
    std::uint64_t z = (s += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  double Uniform() { return static_cast<double>(Next() >> 11) * 0x1.0p-53; }  // [0, 1)
};

}  // namespace

void SurfaceSampleOptions::Validate(const std::string& p) const {
  if (count <= 0) InvalidArgument(p + ".count", count, "must be > 0");
  if (facing_W) {
    if (!facing_W->allFinite() || facing_W->norm() == 0.0)
      InvalidArgument(p + ".facing_W.norm", facing_W->norm(), "must be finite and > 0");
    if (!(min_cos >= -1.0 && min_cos < 1.0)) InvalidArgument(p + ".min_cos", min_cos, "must be in [-1, 1)");
  }
}

std::vector<SurfaceSample> SampleSurface(const TriangleMesh& rest, const SurfaceSampleOptions& opt) {
  opt.Validate();
  const Eigen::Index nf = rest.F.cols();
  std::vector<double> cum(static_cast<size_t>(nf), 0.0);
  double total = 0.0;
  for (Eigen::Index f = 0; f < nf; ++f) {
    const Vec3 a = rest.V.col(rest.F(0, f)), b = rest.V.col(rest.F(1, f)), c = rest.V.col(rest.F(2, f));
    const Vec3 n2 = (b - a).cross(c - a);  // 2·area·normal
    double area = 0.5 * n2.norm();
    if (opt.facing_W && !(n2.norm() > 0 && n2.normalized().dot(opt.facing_W->normalized()) > opt.min_cos)) area = 0.0;
    total += area;
    cum[f] = total;
  }
  if (!(total > 0.0)) InvalidArgument("samples.facing_W", "filter", "keeps no surface face of positive area");
  SplitMix64 rng{opt.seed};
  std::vector<SurfaceSample> out(static_cast<size_t>(opt.count));
  for (auto& s : out) {
    const double target = rng.Uniform() * total;
    auto it = std::upper_bound(cum.begin(), cum.end(), target);
    if (it == cum.end()) --it;
    // skip zero-area (filtered) faces that share the cumulative value
    s.face = static_cast<int>(it - cum.begin());
    // uniform point in a triangle (Osada et al.): sqrt warp of the first coordinate
    const double r1 = std::sqrt(rng.Uniform()), r2 = rng.Uniform();
    s.bary = Vec3(1.0 - r1, r1 * (1.0 - r2), r1 * r2);
  }
  return out;
}

Points EvaluateSamples(const TriangleMesh& mesh, const std::vector<SurfaceSample>& samples) {
  Points P(3, static_cast<Eigen::Index>(samples.size()));
  for (size_t i = 0; i < samples.size(); ++i) {
    const auto& s = samples[i];
    SB_CHECK(s.face >= 0 && s.face < mesh.NumFaces());
    P.col(static_cast<Eigen::Index>(i)) = s.bary[0] * mesh.V.col(mesh.F(0, s.face)) +
                                          s.bary[1] * mesh.V.col(mesh.F(1, s.face)) +
                                          s.bary[2] * mesh.V.col(mesh.F(2, s.face));
  }
  return P;
}

}  // namespace sb::sim
