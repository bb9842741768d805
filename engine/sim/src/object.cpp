#include "softbench/sim/object.h"

#include <cmath>

#include "softbench/common/check.h"
#include "softbench/common/object_kinds.h"

namespace sb::sim {
namespace {

void RequirePositive(const std::string& field, double v) {
  if (!(v > 0.0) || !std::isfinite(v)) InvalidArgument(field, v, "must be finite and > 0");
}
void RequireNonNegative(const std::string& field, double v) {
  if (!(v >= 0.0) || !std::isfinite(v)) InvalidArgument(field, v, "must be finite and >= 0");
}
void RequireAtLeast(const std::string& field, int v, int lo) {
  if (v < lo) InvalidArgument(field, v, "must be >= " + std::to_string(lo));
}

}  // namespace

// The names and families come from the registry (softbench/common/object_kinds.h), whose order the
// enumerators follow; kCustomTet (tests, imports) is the engine's own.
std::string ToString(ObjectKind kind) {
  if (kind == ObjectKind::kCustomTet) return "custom";
  const auto& reg = ObjectKindRegistry();
  const size_t i = static_cast<size_t>(kind);
  SB_CHECK(i < reg.size());
  return reg[i].name;
}

ObjectKind ParseObjectKind(const std::string& name) {
  const auto& reg = ObjectKindRegistry();
  SB_CHECK(reg.size() == static_cast<size_t>(ObjectKind::kCustomTet));  // one enumerator per registered kind
  for (size_t i = 0; i < reg.size(); ++i)
    if (name == reg[i].name) return static_cast<ObjectKind>(i);
  if (name == "custom") return ObjectKind::kCustomTet;
  std::string names;
  for (const auto& n : ObjectKindNames()) names += n + ", ";
  InvalidArgument("object.kind", name, "must be one of " + names + "custom");
}

bool IsTetKind(ObjectKind kind) {
  if (kind == ObjectKind::kCustomTet) return true;
  return ObjectKindRegistry().at(static_cast<size_t>(kind)).tet;
}

void Material::Validate(const std::string& p) const {
  RequirePositive(p + ".youngs_modulus", youngs_modulus);
  if (!(poisson_ratio > -1.0 && poisson_ratio < 0.5))
    InvalidArgument(p + ".poisson_ratio", poisson_ratio, "must be in (-1, 0.5)");
  RequireNonNegative(p + ".elastic_damping", elastic_damping);
  RequirePositive(p + ".density", density);
  RequirePositive(p + ".stretch_stiffness", stretch_stiffness);
  RequireNonNegative(p + ".bend_stiffness", bend_stiffness);
  RequireNonNegative(p + ".spring_damping", spring_damping);
  RequirePositive(p + ".total_mass", total_mass);
  RequireNonNegative(p + ".mass_damping", mass_damping);
}

void ObjectSpec::Validate(const std::string& p) const {
  material.Validate(p + ".material");
  if (!X_WO.matrix().allFinite()) InvalidArgument(p + ".X_WO", "non-finite", "must be finite");
  const Mat3 RtR = X_WO.linear().transpose() * X_WO.linear();
  if (!RtR.isIdentity(1e-9) || X_WO.linear().determinant() < 0)
    InvalidArgument(p + ".X_WO", "non-rigid rotation", "must be a proper rotation");
  const std::string sz = p + ".size", nd = p + ".nodes";
  switch (kind) {
    case ObjectKind::kCustomTet: {
      if (custom_nodes_O.cols() < 4) InvalidArgument(p + ".custom_nodes_O.cols", custom_nodes_O.cols(), "must be >= 4");
      if (custom_tets.cols() < 1) InvalidArgument(p + ".custom_tets.cols", custom_tets.cols(), "must be >= 1");
      for (Eigen::Index t = 0; t < custom_tets.cols(); ++t)
        for (int k = 0; k < 4; ++k)
          if (custom_tets(k, t) < 0 || custom_tets(k, t) >= custom_nodes_O.cols())
            InvalidArgument(p + ".custom_tets[" + std::to_string(t) + "]", custom_tets(k, t),
                            "node index must be in [0, " + std::to_string(custom_nodes_O.cols()) + ")");
      if (!custom_nodes_O.allFinite()) InvalidArgument(p + ".custom_nodes_O", "non-finite", "must be finite");
      return;
    }
    case ObjectKind::kString:
      RequirePositive(sz + ".x", size.x());
      RequirePositive(sz + ".y", size.y());
      RequireAtLeast(nd + ".x", nodes.x(), 2);
      RequireAtLeast(p + ".tube_sides", tube_sides, 3);
      return;
    case ObjectKind::kCloth:
      RequirePositive(sz + ".x", size.x());
      RequirePositive(sz + ".y", size.y());
      RequireAtLeast(nd + ".x", nodes.x(), 2);
      RequireAtLeast(nd + ".y", nodes.y(), 2);
      return;
    case ObjectKind::kShoeSole:
      RequirePositive(sz + ".x", size.x());
      RequirePositive(sz + ".y", size.y());
      RequirePositive(sz + ".z", size.z());
      RequireAtLeast(nd + ".x", nodes.x(), 8);
      RequireAtLeast(nd + ".y", nodes.y(), 1);
      RequireAtLeast(nd + ".z", nodes.z(), 2);
      return;
    case ObjectKind::kFoamCylinder:
      RequirePositive(sz + ".x", size.x());
      RequirePositive(sz + ".y", size.y());
      RequireAtLeast(nd + ".x", nodes.x(), 2);
      RequireAtLeast(nd + ".y", nodes.y(), 1);
      return;
    case ObjectKind::kConvolutedFoam:
      RequireNonNegative(p + ".bump_height", bump_height);
      if (bump_height > 0) RequirePositive(p + ".bump_period", bump_period);
      [[fallthrough]];
    case ObjectKind::kRope:
    case ObjectKind::kPaper:
    case ObjectKind::kFoamBlock:
      RequirePositive(sz + ".x", size.x());
      RequirePositive(sz + ".y", size.y());
      RequirePositive(sz + ".z", size.z());
      RequireAtLeast(nd + ".x", nodes.x(), 2);
      RequireAtLeast(nd + ".y", nodes.y(), 2);
      RequireAtLeast(nd + ".z", nodes.z(), 2);
      return;
  }
}

ObjectSpec RopeSpec() {
  ObjectSpec s;
  s.kind = ObjectKind::kRope;
  s.size = {0.7, 0.01, 0.01};
  s.nodes = {50, 3, 3};  // 3×3 across + mirrored split: no chiral drift (docs/engine.md)
  s.material.youngs_modulus = 1e7;
  s.material.density = 500.0;  // 35 g
  return s;
}

ObjectSpec StringSpec() {
  ObjectSpec s;
  s.kind = ObjectKind::kString;
  s.size = {0.7, 0.01, 0.0};
  s.nodes = {50, 1, 1};
  s.material.stretch_stiffness = 1e4;  // EA = ks·l0 ≈ 143 N
  s.material.bend_stiffness = 100.0;
  s.material.total_mass = 0.035;
  return s;
}

ObjectSpec ClothSpec() {
  ObjectSpec s;
  s.kind = ObjectKind::kCloth;
  s.size = {0.297, 0.21, 0.0};
  s.nodes = {15, 11, 1};
  s.material.stretch_stiffness = 1e3;
  s.material.bend_stiffness = 10.0;
  s.material.total_mass = 0.005;  // 80 g/m²
  return s;
}

ObjectSpec PaperSpec() {
  ObjectSpec s;
  s.kind = ObjectKind::kPaper;
  s.size = {0.297, 0.21, 0.001};
  s.nodes = {13, 9, 2};
  // A one-element-thick linear tet plate locks in bending, so the nominal E is far below
  // paper's (~3 GPa at 0.1 mm); this value gives a visibly drooping but self-supporting sheet.
  s.material.youngs_modulus = 1e6;
  s.material.density = 80.0;  // 80 g/m² at 1 mm
  return s;
}

ObjectSpec FoamBlockSpec() {
  ObjectSpec s;
  s.kind = ObjectKind::kFoamBlock;
  s.size = {0.2, 0.05, 0.05};
  s.nodes = {16, 5, 5};
  s.material.youngs_modulus = 1e5;
  s.material.density = 50.0;
  return s;
}

ObjectSpec ShoeSoleSpec() {
  ObjectSpec s;
  s.kind = ObjectKind::kShoeSole;
  s.size = {0.28, 0.10, 0.02};
  s.nodes = {32, 3, 3};  // outline points, rings, layers
  s.material.youngs_modulus = 3e5;
  s.material.density = 250.0;
  return s;
}

ObjectSpec FoamCylinderSpec() {
  ObjectSpec s;
  s.kind = ObjectKind::kFoamCylinder;
  s.size = {0.3, 0.06, 0.0};
  s.nodes = {16, 2, 1};  // layers along x, rings
  s.material.youngs_modulus = 5e4;
  s.material.density = 30.0;
  return s;
}

ObjectSpec ConvolutedFoamSpec() {
  ObjectSpec s;
  s.kind = ObjectKind::kConvolutedFoam;
  // grid spacing = period/4 in x and y, so every peak and valley is a node
  s.size = {0.25, 0.1875, 0.01};
  s.nodes = {17, 13, 2};
  s.bump_height = 0.01;
  s.bump_period = 0.0625;
  s.material.youngs_modulus = 3e4;
  s.material.density = 30.0;
  return s;
}

ObjectSpec DefaultSpec(ObjectKind kind) {
  switch (kind) {
    case ObjectKind::kRope: return RopeSpec();
    case ObjectKind::kString: return StringSpec();
    case ObjectKind::kCloth: return ClothSpec();
    case ObjectKind::kPaper: return PaperSpec();
    case ObjectKind::kFoamBlock: return FoamBlockSpec();
    case ObjectKind::kShoeSole: return ShoeSoleSpec();
    case ObjectKind::kFoamCylinder: return FoamCylinderSpec();
    case ObjectKind::kConvolutedFoam: return ConvolutedFoamSpec();
    case ObjectKind::kCustomTet: break;
  }
  InvalidArgument("object.kind", ToString(kind), "has no default spec");
}

double Stiffness(const ObjectSpec& spec) {
  return IsTetKind(spec.kind) ? spec.material.youngs_modulus : spec.material.stretch_stiffness;
}

void SetStiffness(ObjectSpec* spec, double value) {
  SB_CHECK(spec != nullptr);
  (IsTetKind(spec->kind) ? spec->material.youngs_modulus : spec->material.stretch_stiffness) = value;
}

std::string StiffnessName(ObjectKind kind) { return IsTetKind(kind) ? "E [Pa]" : "ks [N/m]"; }

}  // namespace sb::sim
