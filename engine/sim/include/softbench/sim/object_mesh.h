#pragma once
/// The discrete model of an object, built once from an ObjectSpec (immutable).
#include "softbench/common/geometry.h"
#include "softbench/sim/object.h"

namespace sb::sim {

/// A spring between two nodes (mass-spring bodies).
struct Spring {
  int a = 0, b = 0;
  double rest_length = 0.0;  ///< [m]
  bool bending = false;      ///< bending link (node two away): stiffness kb, else ks
};

struct ObjectMesh {
  Points rest_nodes_W;                 ///< 3×N rest node positions in W [m]
  Eigen::VectorXd node_mass;           ///< N lumped masses [kg], all > 0
  Eigen::Matrix4Xi tets;               ///< 4×T (tet kinds), every tet positively oriented
  std::vector<Spring> springs;         ///< mass-spring kinds
  /// Visible surface at rest in W: tet kinds: boundary faces (CCW seen from outside),
  /// vertices = the surface nodes; cloth: every triangle twice (both windings), vertices =
  /// all nodes; string: a tube of `tube_sides` around the centreline.
  TriangleMesh rest_surface_W;
  /// For tet kinds and cloth: surface vertex i is node surface_node[i]. Empty for string
  /// (its tube vertices are computed from the centreline, see SimWorld::SurfaceMesh).
  std::vector<int> surface_node;

  int NumNodes() const { return static_cast<int>(rest_nodes_W.cols()); }
  int NumTets() const { return static_cast<int>(tets.cols()); }
};

/// Builds the mesh of `spec` (validates it first; throws std::invalid_argument).
/// Custom tet meshes with a non-positive tet volume are rejected here
/// ("object.custom_tets[3] volume = -1e-6: must be > 0").
ObjectMesh BuildObjectMesh(const ObjectSpec& spec);

/// Signed volume of tet (a,b,c,d): (b−a)·((c−a)×(d−a)) / 6 [m³].
double SignedTetVolume(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d);

/// Tube surface around a polyline (string rendering). centre: 3×N (N ≥ 2), radius [m],
/// sides ≥ 3. Vertices: N·sides (ring k around node k), then the two end-cap centres;
/// faces outward. The ring frame starts from `first_normal` (projected orthogonal to the
/// first tangent; default: the coordinate axis least aligned with it) and is
/// parallel-transported along the curve, so the tube does not twist.
TriangleMesh TubeAroundPolyline(const Points& centre, double radius, int sides, const Vec3* first_normal = nullptr);

}  // namespace sb::sim
