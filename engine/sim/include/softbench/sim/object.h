#pragma once
/// Deformable object specifications: what to build, how big, how stiff.
///
/// Every object is built by the project in its own frame O and placed in the world by
/// X_WO (world z up, gravity −z). Units: SI ([m], [kg], [Pa], [N/m], [s]).
///
/// Two model families (docs/engine.md gives the measurements behind them):
///  - tet bodies (rope, paper, foam_block, shoe_sole, foam_cylinder, convoluted_foam, custom):
///    linear tetrahedra, stiffness = Young's modulus E [Pa] and Poisson ratio ν.
///  - mass-spring bodies (string, cloth): clamped-SPD springs, stiffness = per-link stretch
///    stiffness ks [N/m] and per-link bending stiffness kb [N/m] (links to the node two away).
///    Note (measured): bending links give almost no bending stiffness around the straight/flat
///    state; use `rope`/`paper` (tet) when bending matters.
#include <cstdint>
#include <string>
#include <vector>

#include "softbench/common/geometry.h"

namespace sb::sim {

/// In the order of the registry (softbench/common/object_kinds.h), which holds the names;
/// kCustomTet last.
enum class ObjectKind {
  kRope,            ///< tet rope, size = (length, thickness, thickness), nodes = (along, across, across)
  kString,          ///< mass-spring polyline along x, size.x = length, size.y = tube diameter (surface only), nodes.x
  kCloth,           ///< mass-spring sheet in the xy plane, size = (x, y, -), nodes = (nx, ny, -)
  kPaper,           ///< thin tet plate, size = (x, y, thickness), nodes = (nx, ny, nz ≥ 2)
  kFoamBlock,       ///< tet box, size = (x, y, z), nodes = (nx, ny, nz)
  kShoeSole,        ///< extruded sole outline: size = (length x, max width y, thickness z),
                    ///< nodes = (outline points, rings, layers)
  kFoamCylinder,    ///< octagonal prism along x: size = (length, across-flats diameter, -),
                    ///< nodes = (layers along x, rings, -)
  kConvolutedFoam,  ///< slab with egg-crate top: size = (x, y, base thickness), nodes = (nx, ny, nz);
                    ///< bump_height, bump_period below
  kCustomTet,       ///< user tet mesh in `custom_nodes_O` / `custom_tets` (tests, imports)
};

/// The registered name (softbench/common/object_kinds.h), or "custom".
std::string ToString(ObjectKind kind);
/// Inverse of ToString; throws std::invalid_argument naming the value.
ObjectKind ParseObjectKind(const std::string& name);
bool IsTetKind(ObjectKind kind);

/// Tet constitutive model. Default kLinearElasticity (Bullet's corotated linear
/// elasticity, btDeformableLinearElasticityForce): same equilibria as Neo-Hookean with the
/// Smith mapping (measured here: foam 16×5×5 E = 1e5 sag 4.173 mm both), and 30 % cheaper
/// per quasi-static command (0.26 s vs 0.38 s, foam block, 120 Hz, 2 busy cores).
/// kNeoHookeanSmith: btDeformableNeoHookeanForce with μ = 4/3 μ_L, λ = λ_L + 5/6 μ_L and
/// damping 0 (its damping is not rotation invariant: docs/engine.md).
enum class ElasticModel { kLinearElasticity, kNeoHookeanSmith };

struct Material {
  // --- tet bodies ---
  double youngs_modulus = 1e5;   ///< E [Pa], > 0
  double poisson_ratio = 0.3;    ///< ν [-], in (-1, 0.5)
  ElasticModel model = ElasticModel::kLinearElasticity;
  /// LE stiffness-proportional damping β [s] (≥ 0; unused by NH). Default 0: measured on the
  /// foam block, β = 0.01 made each step 2.5× dearer (CG iterations) and a quasi-static
  /// command 3× dearer, with the same equilibrium; mass damping alone settles it.
  double elastic_damping = 0.0;
  double density = 50.0;         ///< ρ [kg/m³], > 0 (lumped V/4 per tet node)
  // --- mass-spring bodies ---
  double stretch_stiffness = 1e3;  ///< ks per structural/shear link [N/m], > 0
  double bend_stiffness = 10.0;    ///< kb per bending link [N/m], ≥ 0
  double spring_damping = 0.01;    ///< along-link damping [N·s/m], ≥ 0
  double total_mass = 0.005;       ///< [kg], > 0 (lumped by length / area)
  // --- both ---
  /// c in f = −c·m·v [1/s], ≥ 0. Does not move equilibria; it also acts as air drag on
  /// free flight (terminal speed g/c ≈ 2 m/s at c = 5), irrelevant for quasi-static use.
  double mass_damping = 5.0;

  void Validate(const std::string& prefix = "material") const;
};

struct ObjectSpec {
  ObjectKind kind = ObjectKind::kFoamBlock;
  Isometry3 X_WO = Isometry3::Identity();  ///< rest pose of the object frame O in W
  Vec3 size = Vec3(0.2, 0.05, 0.05);       ///< [m], meaning per kind (see ObjectKind)
  Eigen::Vector3i nodes = Eigen::Vector3i(16, 5, 5);  ///< resolution, meaning per kind
  double bump_height = 0.0;   ///< convoluted foam: egg-crate peak-to-valley [m]
  double bump_period = 0.0;   ///< convoluted foam: egg-crate period [m]
  int tube_sides = 8;         ///< string: sides of the rendered tube surface
  Material material;

  Points custom_nodes_O;          ///< kCustomTet: rest nodes in O [m]
  Eigen::Matrix4Xi custom_tets;   ///< kCustomTet: node indices; must have positive volume

  /// Throws std::invalid_argument "<prefix>.<field> = <value>: <expected>".
  void Validate(const std::string& prefix = "object") const;
};

/// Defaults per object (the benchmark's objects), X_WO = identity. In O every object is
/// centred in x and y, its length along x, its bottom at z = 0 (cloth: in the plane z = 0;
/// string: centreline at z = radius).
ObjectSpec RopeSpec();            ///< 0.7 m × 1 cm, 50×3×3, E = 1e7 Pa, ρ = 500 kg/m³ (35 g)
ObjectSpec StringSpec();          ///< 0.7 m, 50 nodes, ks = 1e4 N/m, 35 g
ObjectSpec ClothSpec();           ///< A4 0.297×0.21, 15×11 nodes, ks = 1e3 N/m, 5 g
/// A4 plate 0.297×0.21×0.001 m, 13×9×2 nodes, E = 1e6 Pa, ρ = 80 (80 g/m²). One linear tet
/// across the thickness locks in bending, so the nominal E is far below real paper's; this
/// value droops 14 mm as a cantilever held along a short edge (E = 1e5: 120 mm).
ObjectSpec PaperSpec();
ObjectSpec FoamBlockSpec();       ///< 0.2×0.05×0.05, 16×5×5, E = 1e5 Pa, ρ = 50
ObjectSpec ShoeSoleSpec();        ///< 0.28×0.10×0.02 sole outline (32 pts, 3 rings, 3 layers), E = 3e5, ρ = 250
ObjectSpec FoamCylinderSpec();    ///< octagon 0.06 across flats, 0.3 long (16 layers, 2 rings), E = 5e4, ρ = 30
ObjectSpec ConvolutedFoamSpec();  ///< 0.25×0.1875×0.01 slab + 1 cm egg-crate (period 6.25 cm), 17×13×2, E = 3e4, ρ = 30
ObjectSpec DefaultSpec(ObjectKind kind);

/// The stiffness knob of a spec as one number: E [Pa] for tet kinds, ks [N/m] for
/// mass-spring kinds. SetStiffness writes the same field (used by sweeps and sag studies).
double Stiffness(const ObjectSpec& spec);
void SetStiffness(ObjectSpec* spec, double value);
/// "E [Pa]" or "ks [N/m]".
std::string StiffnessName(ObjectKind kind);

}  // namespace sb::sim
