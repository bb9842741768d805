#pragma once
/// The deformation-Jacobian variants (scenario key servo.jacobian), registered once.
///
/// Everything that names a variant reads this list: the scenario parser (which values
/// servo.jacobian accepts), `softbench list`, `softbench jacobians` (which variants it
/// compares), `softbench perf` and softbench_micro (which ones they time), the episode runner
/// (summary.json "privileged") and the servo module's factory MakeJacobian
/// (controller/servo/src/jacobian.cpp). It depends on nothing (no Eigen, no engine), so the
/// Bullet-free parsers-only build (fuzz/) compiles it too.
///
/// Adding a variant: write controller/servo/src/jacobian_<name>.cpp defining
///   std::unique_ptr<JacobianProvider> variants::<Factory>(const lattice::LatticeModel&,
///       const NodePartition&, const JacobianOptions&);
/// (list the file in controller/servo/CMakeLists.txt) and add its line to
/// SB_JACOBIAN_VARIANTS below. The factory column is read only by the servo module.
#include <string>
#include <vector>

namespace sb::servo {

/// Properties of a variant, as bit flags.
enum JacobianTraits : unsigned {
  kNoTraits = 0,
  /// Differentiates a nonlinear solve (one or two solves per perturbed DOF): orders of
  /// magnitude slower than the closed forms, and only as good as the solve's convergence
  /// (status not_converged when a solve stops at its cap).
  kNumericSolve = 1u << 0,
  /// Uses information a real robot does not have (the simulator's state); an episode that
  /// uses it is marked summary.json "privileged".
  kPrivileged = 1u << 1,
  /// Built by the episode runner around the ground truth, not by MakeJacobian (which throws
  /// for it unless a factory was registered with RegisterJacobian).
  kRunnerProvided = 1u << 2,
  /// Dense Schur complement over all non-gripped nodes: cost cubic in the lattice size
  /// (softbench perf times it only on lattices up to 600 nodes).
  kDenseCost = 1u << 3,
  /// J_sp unchanged when the whole scene is translated (tests/controller/servo checks every
  /// variant: the ones with this flag to 1e-6, the others must change).
  kTranslationInvariant = 1u << 4,
};

// X(name, factory, traits, description): one line per variant, in `softbench list` order.
#define SB_JACOBIAN_VARIANTS(X)                                                                            \
  X("paper", Paper, kDenseCost,                                                                            \
    "the paper's eq. (9)-(24) as printed: A_i on absolute coordinates, summed scalar rows in Q")           \
  X("paper-centred", PaperCentred, kDenseCost | kTranslationInvariant,                                     \
    "the paper's construction with A_i, w_i centred at node i and full 3-row blocks in Q")        \
  X("exact", Exact, kTranslationInvariant,                                                                 \
    "implicit-function Jacobian of the ARAP gradient with the exact polar-rotation derivative")             \
  X("numeric", Numeric, kNumericSolve | kTranslationInvariant,                                             \
    "central differences through the nonlinear ARAP solve (ARAP-SS)")                                      \
  X("laplacian", Laplacian, kTranslationInvariant, "rotations frozen: H = L (x) I")                        \
  X("diminishing-rigidity", DiminishingRigidity, kTranslationInvariant,                                    \
    "Berenson et al. 2013 heuristic (distance-decayed rigid motion)")                                      \
  X("sim", RunnerProvided, kNumericSolve | kPrivileged | kRunnerProvided | kTranslationInvariant,          \
    "the simulator's own: central differences on clones of the Bullet world (bench-provided)")

struct JacobianVariant {
  const char* name;
  unsigned traits;  ///< JacobianTraits bits
  const char* description;
  bool Has(JacobianTraits t) const { return (traits & t) != 0; }
};

#define SB_JACOBIAN_VARIANT_ENTRY(name, factory, traits, description) JacobianVariant{name, traits, description},
inline constexpr JacobianVariant kJacobianVariants[] = {SB_JACOBIAN_VARIANTS(SB_JACOBIAN_VARIANT_ENTRY)};
#undef SB_JACOBIAN_VARIANT_ENTRY

/// The entry of `name`, or nullptr.
inline const JacobianVariant* FindJacobianVariant(const std::string& name) {
  for (const auto& v : kJacobianVariants)
    if (name == v.name) return &v;
  return nullptr;
}

/// Every registered name, in list order (for OneOf checks and loops).
inline std::vector<std::string> JacobianVariantNames() {
  std::vector<std::string> n;
  for (const auto& v : kJacobianVariants) n.emplace_back(v.name);
  return n;
}

/// True if `name` is registered and has trait `t`.
inline bool JacobianHas(const std::string& name, JacobianTraits t) {
  const JacobianVariant* v = FindJacobianVariant(name);
  return v != nullptr && v->Has(t);
}

}  // namespace sb::servo
