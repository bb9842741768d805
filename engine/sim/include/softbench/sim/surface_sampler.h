#pragma once
/// Object points as barycentric samples of the REST surface: each point is
/// (surface triangle, barycentric), so its true position is known at every step by
/// evaluating the same triangle on the current surface mesh (same topology).
#include <cstdint>
#include <optional>
#include <vector>

#include "softbench/common/geometry.h"

namespace sb::sim {

struct SurfaceSample {
  int face = 0;       ///< column of TriangleMesh::F
  Vec3 bary;          ///< barycentric weights of F(0..2, face), ≥ 0, sum 1
};

struct SurfaceSampleOptions {
  int count = 1000;            ///< number of samples, > 0
  std::uint64_t seed = 1;      ///< deterministic: same mesh + options → same samples
  /// Keep only faces whose rest normal n satisfies n·facing_W > min_cos (e.g. +z and 0 =
  /// the upper half of a rope: the paper's semi-cylinder). Unset: all faces.
  std::optional<Vec3> facing_W;
  double min_cos = 0.0;
  void Validate(const std::string& prefix = "samples") const;
};

/// Area-weighted uniform samples on `rest`. Throws std::invalid_argument for bad options
/// or if the filter keeps no face of positive area. Uses its own PRNG (splitmix64), not rand().
std::vector<SurfaceSample> SampleSurface(const TriangleMesh& rest, const SurfaceSampleOptions& opt);

/// Positions (3×M) of the samples on `mesh` (same faces as the sampled mesh) [m].
Points EvaluateSamples(const TriangleMesh& mesh, const std::vector<SurfaceSample>& samples);

}  // namespace sb::sim
