#pragma once
/// The benchmark's object kinds, registered once (common/src/object_kinds.cpp). The scenario
/// parser (`object.kind`), `softbench list`, `softbench perf`, the engine (sb::sim::ObjectKind,
/// whose enumerators follow this order) and the trackers' per-kind choices read this list.
/// Bullet-free: the parsers-only build and the fuzzers include it.
///
/// Adding a kind: its entry here, its enumerator in engine/sim/include/softbench/sim/object.h
/// (same position), its mesh and defaults in engine/sim/src/object.cpp and object_mesh.cpp.
#include <string>
#include <string_view>
#include <vector>

namespace sb {

struct ObjectKindInfo {
  const char* name;         ///< scenario value of object.kind, e.g. "foam_block"
  bool tet;                 ///< tetrahedral body: stiffness E [Pa], ν; else mass-spring: ks, kb [N/m]
  bool linear;              ///< a rope-like object (long and thin): trackers use the linear-object settings
  const char* description;  ///< one line for `softbench list`
};

/// Every kind, in the order of sb::sim::ObjectKind.
const std::vector<ObjectKindInfo>& ObjectKindRegistry();
/// The names, in registry order.
std::vector<std::string> ObjectKindNames();
/// nullptr when `name` is not a registered kind.
const ObjectKindInfo* FindObjectKind(std::string_view name);
/// True for a registered linear kind (rope, string); false for anything else.
bool IsLinearObjectKind(std::string_view name);

}  // namespace sb
