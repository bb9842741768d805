#include "softbench/common/object_kinds.h"

namespace sb {

const std::vector<ObjectKindInfo>& ObjectKindRegistry() {
  static const std::vector<ObjectKindInfo> k = {
      {"rope", true, true, "tet rope 0.7 m × 1 cm (E, ν), bends"},
      {"string", false, true, "mass-spring polyline 0.7 m (ks); no bending stiffness"},
      {"cloth", false, false, "mass-spring A4 sheet (ks, kb)"},
      {"paper", true, false, "one-layer tet A4 plate 1 mm (E, ν)"},
      {"foam_block", true, false, "tet box 0.2 × 0.05 × 0.05 m (E, ν)"},
      {"shoe_sole", true, false, "extruded sole outline 0.28 × 0.10 × 0.02 m (E, ν)"},
      {"foam_cylinder", true, false, "octagonal prism 0.3 m × 6 cm (E, ν)"},
      {"convoluted_foam", true, false, "1 cm slab with an egg-crate top (E, ν)"},
  };
  return k;
}

std::vector<std::string> ObjectKindNames() {
  std::vector<std::string> names;
  for (const auto& k : ObjectKindRegistry()) names.emplace_back(k.name);
  return names;
}

const ObjectKindInfo* FindObjectKind(std::string_view name) {
  for (const auto& k : ObjectKindRegistry())
    if (name == k.name) return &k;
  return nullptr;
}

bool IsLinearObjectKind(std::string_view name) {
  const ObjectKindInfo* k = FindObjectKind(name);
  return k && k->linear;
}

}  // namespace sb
