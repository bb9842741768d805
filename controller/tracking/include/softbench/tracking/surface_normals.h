#pragma once
/// Surface normals of the object and the visible subset p_v (paper §IV-B).
///
/// Rest normals n^u are given by the caller or estimated once from p^u; per frame they are
/// carried to the deformed shape by each tet's deformation gradient F_t (normals transform
/// with F_t^{-T}), which is exact for the piecewise-linear lattice map p = B s.
#include <cstdint>
#include <vector>

#include "softbench/lattice/lattice.h"

namespace sb::tracking {

/// Unit normals of the rest cloud. `two_sided[j]` marks points with no detectable inside
/// (thin sheets): they are treated as visible from both sides.
struct RestNormals {
  Points n_u;                      ///< 3×n unit normals (outward where known)
  std::vector<uint8_t> two_sided;  ///< size n
};

/// Estimates rest normals by PCA over the k nearest neighbours of each point of p_u, and
/// orients each outward: the side of the tangent plane with more object points within a
/// slab of half-width `probe_radius` [m] around the normal line is "inside"; if neither side
/// has any, the point is two-sided (a sheet). O(n²) — run once at set-up.
/// Precondition: p_u has >= k finite columns.
RestNormals EstimateRestNormals(const Points& p_u, int k = 10, double probe_radius = 0.015);

/// Carries the rest normals through the lattice deformation s^u -> s (3×nl).
class NormalTransfer {
 public:
  explicit NormalTransfer(const lattice::LatticeModel& model);
  /// n_c (3×n, resized if needed) = normalize(F_t^{-T} n_u), t the tet of each point,
  /// computed as the cofactor of F_t (sign-corrected), so a flat or inverted tet still gives
  /// a finite normal; a zero-length result falls back to n_u.
  void Apply(const Points& s, const Points& n_u, Points* n_c);

 private:
  const lattice::LatticeModel* model_;
  std::vector<Mat3> Du_inv_;   // per tet: inverse rest edge matrix
  std::vector<Mat3> cof_;      // per tet scratch: cofactor of F (= det F · F^{-T})
};

/// Indices of the points of p (3×n, normals n) whose normal makes an angle > 90° with the
/// sightline from the camera centre p_WC (n·(p − p_WC) < 0), plus all two-sided points.
/// Returns the count; *visible is resized to it.
int SelectVisible(const Points& p, const Points& n, const std::vector<uint8_t>& two_sided, const Vec3& p_WC,
                  std::vector<int>* visible);

}  // namespace sb::tracking
