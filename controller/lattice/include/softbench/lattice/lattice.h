#pragma once
/// The lattice of paper §III: a box of nx×ny×nz nodes around the object's rest point
/// cloud p^u, aligned with its principal axes, tetrahedralised, with every object point
/// bound to its enclosing tet by barycentric coordinates (eq. 1).
///
/// The model is immutable once built (topology, rest shape s^u, weights, binding);
/// per-frame state (s^c, R_i, p^c) lives elsewhere and is sized from the model.
/// All coordinates are in whatever frame p^u was given in (normally the world frame W at
/// the reference pose) [m].
#include <Eigen/SparseCore>
#include <array>
#include <optional>
#include <vector>

#include "softbench/common/geometry.h"

namespace sb::lattice {

enum class EdgeWeights {
  kUniform,    ///< w_ij = 1 (the paper's choice).
  kCotangent,  ///< linear-FEM stiffness of the tets (positive part clamped).
};

struct LatticeOptions {
  /// Nodes per lattice axis. Axis 0 is the principal axis of largest extent, then 1, 2
  /// (unless `axes` overrides). Defaults: 15×3×3 rope, 8×8×3 sheets, 8×4×4 volumes.
  std::array<int, 3> nodes = {8, 8, 3};
  double margin = 0.01;  ///< box enlargement per side [m] (paper: 1 cm).
  /// Optional override of the lattice axes: columns are the unit axes in the p^u frame
  /// (must be orthonormal, right-handed). Empty: PCA of p^u, sorted by extent.
  std::optional<Mat3> axes;
  EdgeWeights weights = EdgeWeights::kUniform;
  /// Drop cells that hold no object point (and nodes no remaining tet uses), §VII-C-4.
  bool prune_empty_cells = false;

  /// Throws std::invalid_argument naming the field, e.g. "lattice.nodes[1] = 1: must be >= 2".
  void Validate(const std::string& prefix = "lattice") const;
};

/// Barycentric binding of one object point: p_j = Σ_k bary[k] · s[nodes[k]]  (eq. 1).
struct PointBinding {
  int tet = -1;
  Eigen::Vector4i nodes = Eigen::Vector4i::Constant(-1);
  Eigen::Vector4d bary = Eigen::Vector4d::Zero();  ///< sums to 1, each >= -eps.
};

class LatticeModel {
 public:
  /// Builds the lattice around p_u (3×n, n >= 4, not degenerate: its points must span 3D
  /// after the margin is added — a flat sheet is fine because the margin gives it thickness).
  /// Throws std::invalid_argument for bad options, empty/non-finite p_u, or a point that no
  /// tet contains (the message names the point index and coordinates).
  static LatticeModel Build(const Points& p_u, const LatticeOptions& options);

  int NumNodes() const { return static_cast<int>(s_u_.cols()); }
  int NumTets() const { return static_cast<int>(tets_.cols()); }
  int NumPoints() const { return static_cast<int>(p_u_.cols()); }
  const LatticeOptions& Options() const { return options_; }

  /// Rest lattice s^u (3×nl) and rest object points p^u (3×n).
  const Points& RestNodes() const { return s_u_; }
  const Points& RestPoints() const { return p_u_; }
  /// Tets as 4×nt node indices, positive orientation at rest.
  const Eigen::Matrix4Xi& Tets() const { return tets_; }

  /// Neighbour sets N_i (first-order: tet-edge neighbours) in CSR form, and per-entry weights
  /// w_ij (symmetric: w_ij = w_ji). Neighbours of i are nbr_index[nbr_offset[i] .. nbr_offset[i+1]).
  const std::vector<int>& NeighbourOffsets() const { return nbr_offset_; }
  const std::vector<int>& NeighbourIndices() const { return nbr_index_; }
  const std::vector<double>& NeighbourWeights() const { return nbr_weight_; }
  int Degree(int i) const { return nbr_offset_[i + 1] - nbr_offset_[i]; }

  /// Graph Laplacian L (nl×nl): L_ii = Σ_j w_ij, L_ij = −w_ij. Symmetric positive semidefinite.
  const Eigen::SparseMatrix<double>& Laplacian() const { return L_; }

  /// Binding of each object point (size n), and the n×nl binding matrix B of eq. (2).
  const std::vector<PointBinding>& Bindings() const { return bindings_; }
  const Eigen::SparseMatrix<double>& BindingMatrix() const { return B_; }
  /// For each tet, the object points bound to it (indices into p^u).
  const std::vector<std::vector<int>>& PointsInTet() const { return points_in_tet_; }

  /// p = embedding of lattice shape s (3×nl) -> object points (3×n), eq. (1).
  Points Embed(const Points& s) const;
  void Embed(const Points& s, Points* p) const;  ///< no allocation if p is sized.

  /// Lattice frame: X_UL maps lattice-grid coordinates (metres along the three lattice
  /// axes, origin at the box corner) into the p^u frame U.
  const Isometry3& FrameUL() const { return X_UL_; }
  /// Box extent along the three lattice axes, margin included [m].
  const Vec3& Extent() const { return extent_; }
  /// Grid index (ix, iy, iz) of node i (before pruning numbering is ix + nx·(iy + ny·iz);
  /// after pruning nodes are renumbered but keep their grid index).
  const Eigen::Vector3i& GridIndex(int i) const { return grid_index_[i]; }
  const std::array<int, 3>& GridSize() const { return options_.nodes; }

 private:
  LatticeOptions options_;
  Points s_u_, p_u_;
  Eigen::Matrix4Xi tets_;
  std::vector<int> nbr_offset_, nbr_index_;
  std::vector<double> nbr_weight_;
  Eigen::SparseMatrix<double> L_, B_;
  std::vector<PointBinding> bindings_;
  std::vector<std::vector<int>> points_in_tet_;
  Isometry3 X_UL_ = Isometry3::Identity();
  Vec3 extent_ = Vec3::Zero();
  std::vector<Eigen::Vector3i> grid_index_;
};

}  // namespace sb::lattice
