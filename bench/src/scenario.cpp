// Scenario schema: one Describe() per struct lists every key with its check; the YAML reader
// and writer in yaml_archive.h both walk it.
#include "softbench/bench/scenario.h"

#include <cctype>
#include <fstream>
#include <sstream>

#include "softbench/bench/controllers.h"
#include "softbench/common/object_kinds.h"
#include "softbench/controller/jacobian_variants.h"
#include "yaml_archive.h"

namespace sb::bench {

using yamlio::InRange;
using yamlio::IntAtLeast;
using yamlio::NonNegative;
using yamlio::OneOf;
using yamlio::Positive;

namespace {
// Caps below are "physically sane for this benchmark" bounds, not tuning: they keep a typo
// (1e9 nodes, 1e6 s) from turning into a huge allocation or an endless episode.
yamlio::Check<int> IntInRange(int lo, int hi) {
  return [lo, hi](const int& v) { return (v >= lo && v <= hi) ? std::string() : fmt::format("must be in [{}, {}]", lo, hi); };
}
yamlio::Check<double> PositiveAtMost(double hi) {
  return [hi](const double& v) { return (v > 0 && v <= hi) ? std::string() : fmt::format("must be in (0, {}]", hi); };
}
yamlio::Check<double> AtMost(double hi) {
  return [hi](const double& v) { return v <= hi ? std::string() : fmt::format("must be <= {}", hi); };
}
yamlio::Check<double> Within(double lim) { return InRange(-lim, lim); }
}  // namespace

template <class Ar>
void Describe(Ar& ar, StiffnessSpec& s) {
  ar.Field("youngs_modulus", s.youngs_modulus, InRange(0.0, 1e12));
  ar.Field("poisson", s.poisson, yamlio::Check<double>([](const double& v) {
             return (v >= 0 && v < 0.5) ? "" : "must be in [0, 0.5)";
           }));
  ar.Field("stretch", s.stretch, InRange(0.0, 1e9));
  ar.Field("bending", s.bending, AtMost(1e9));
}

template <class Ar>
void Describe(Ar& ar, ObjectSpec& o) {
  ar.Field("kind", o.kind, OneOf(ObjectKindNames()));  // the registry: softbench/common/object_kinds.h
  ar.Field("stiffness", o.stiffness);
  ar.Field("density", o.density, InRange(0.0, 1e5));
  ar.Field("mass", o.mass, InRange(0.0, 1e3));
  ar.Field("mass_damping", o.mass_damping, AtMost(1e3));
  ar.Elements("resolution", o.resolution, IntInRange(0, 200));
  ar.Elements("size", o.size, InRange(0.0, 10.0));
  ar.Field("position", o.position);  // range: Validate (optional)
  ar.Elements("rpy", o.rpy, Within(100.0));
  ar.Field("surface_samples", o.surface_samples, IntInRange(4, 1000000));
  ar.Field("surface_facing", o.surface_facing, OneOf({"all", "up"}));
}

template <class Ar>
void Describe(Ar& ar, LatticeSpec& l) {
  ar.Elements("nodes", l.nodes, IntInRange(2, 100));
  ar.Field("margin", l.margin, InRange(0.0, 1.0));
  ar.Field("weights", l.weights, OneOf({"uniform", "cotangent"}));
  ar.Field("prune_empty_cells", l.prune_empty_cells);
}

template <class Ar>
void Describe(Ar& ar, GripperSpec& g) {
  ar.Field("name", g.name);
  ar.Elements("grasp", g.grasp, Within(10.0));
  ar.Field("regrasp", g.regrasp);  // range: Validate (optional)
  ar.Field("radius", g.radius, PositiveAtMost(1.0));
  ar.Field("k_nearest", g.k_nearest, IntInRange(0, 100000));
}

template <class Ar>
void Describe(Ar& ar, GripperMove& m) {
  ar.Elements("translate", m.translate, Within(10.0));
  ar.Elements("rotate", m.rotate, Within(100.0));
}

template <class Ar>
void Describe(Ar& ar, PathSegment& s) {
  ar.Field("duration", s.duration, PositiveAtMost(600.0));
  ar.Field("grippers", s.grippers);
}

template <class Ar>
void Describe(Ar& ar, PathSpec& p) {
  ar.Field("from", p.from, OneOf({"rest", "previous"}));
  ar.Field("segments", p.segments);
  ar.Field("settle", p.settle, InRange(0.0, 600.0));
}

template <class Ar>
void Describe(Ar& ar, RegionSpec& r) {
  ar.Field("kind", r.kind, OneOf({"full", "sections", "quarter", "outer_surface", "nodes"}));
  ar.Field("axis", r.axis, yamlio::Check<int>([](const int& v) { return (v >= 0 && v <= 2) ? "" : "must be 0, 1 or 2"; }));
  ar.Field("of", r.of, IntInRange(1, 100));
  ar.Elements("sections", r.sections, IntAtLeast(1));
  ar.Elements("nodes", r.nodes, IntAtLeast(0));
  ar.Field("half_axis", r.half_axis,
           yamlio::Check<int>([](const int& v) { return (v >= -1 && v <= 2) ? "" : "must be -1 (off), 0, 1 or 2"; }));
  ar.Field("half_side", r.half_side,
           yamlio::Check<int>([](const int& v) { return (v == -1 || v == 1) ? "" : "must be -1 or 1"; }));
}

template <class Ar>
void Describe(Ar& ar, ServoSpec& s) {
  ar.Field("region", s.region);
  ar.Field("action_mask", s.action_mask, OneOf({"full", "translation", "planar"}));
  ar.Field("jacobian", s.jacobian, OneOf(servo::JacobianVariantNames()));
  ar.Field("gain", s.gain, PositiveAtMost(100.0));
  ar.Elements("axis_gains", s.axis_gains, InRange(0.0, 100.0));
  ar.Field("ramp", s.ramp, InRange(0.0, 600.0));
  ar.Field("max_linear_speed", s.max_linear_speed, PositiveAtMost(10.0));
  ar.Field("max_angular_speed", s.max_angular_speed, PositiveAtMost(100.0));
  ar.Field("damping", s.damping, InRange(0.0, 1e6));
  ar.Field("jacobian_every", s.jacobian_every, IntInRange(0, 100000));  // 0 = auto (see scenario.h)
  ar.Field("sim_stiffness_scale", s.sim_stiffness_scale, PositiveAtMost(1e6));
  ar.Field("sim_settle_tolerance", s.sim_settle_tolerance, PositiveAtMost(0.01));
  ar.Field("sim_settle_max_time", s.sim_settle_max_time, PositiveAtMost(600.0));
  ar.Elements("probe_jacobians", s.probe_jacobians, yamlio::Check<std::string>([](const std::string& v) {
                return (!servo::FindJacobianVariant(v) || servo::JacobianHas(v, servo::kRunnerProvided)) ? "a registered Jacobian variant other than sim" : "";
              }));
}

template <class Ar>
void Describe(Ar& ar, NoiseSpec& n) {
  ar.Field("enabled", n.enabled);
  ar.Field("scale", n.scale, InRange(0.0, 100.0));
  ar.Field("dropout", n.dropout, InRange(0.0, 0.9));
}

template <class Ar>
void Describe(Ar& ar, IntrinsicsSpec& i) {
  ar.Field("width", i.width, IntInRange(8, 4096));
  ar.Field("height", i.height, IntInRange(8, 4096));
  ar.Field("fx", i.fx, PositiveAtMost(1e5));
  ar.Field("fy", i.fy, PositiveAtMost(1e5));
  ar.Field("cx", i.cx, Within(1e5));
  ar.Field("cy", i.cy, Within(1e5));
  ar.Field("near", i.near, PositiveAtMost(100.0));
  ar.Field("far", i.far, PositiveAtMost(1000.0));
}

template <class Ar>
void Describe(Ar& ar, CameraSpec& c) {
  ar.Elements("eye", c.eye, Within(100.0));
  ar.Elements("target", c.target, Within(100.0));
  ar.Elements("up", c.up, Within(100.0));
  ar.Field("intrinsics", c.intrinsics);
  ar.Field("noise", c.noise);
}

template <class Ar>
void Describe(Ar& ar, TableSpec& t) {
  ar.Field("enabled", t.enabled);
  ar.Field("height", t.height, Within(10.0));
  ar.Field("friction", t.friction, InRange(0.0, 10.0));
}

template <class Ar>
void Describe(Ar& ar, SimSpec& s) {
  ar.Field("mode", s.mode, OneOf({"quasi_static", "dynamic"}));
  ar.Field("control_rate", s.control_rate, InRange(1.0, 1000.0));
  ar.Field("dt", s.dt, InRange(0.0, 0.1));
  ar.Field("gravity", s.gravity, InRange(0.0, 100.0));
}

template <class Ar>
void Describe(Ar& ar, StopSpec& s) {
  ar.Field("duration", s.duration, PositiveAtMost(3600.0));
  ar.Field("max_steps", s.max_steps, IntInRange(0, 1000000));
  ar.Field("threshold", s.threshold, PositiveAtMost(1.0));
  ar.Field("stall_window", s.stall_window, PositiveAtMost(3600.0));
  ar.Field("stall_time_constants", s.stall_time_constants, InRange(0.0, 1000.0));
  ar.Field("stall_ratio", s.stall_ratio, InRange(0.0, 1.0));
  ar.Field("diverge_factor", s.diverge_factor, yamlio::Check<double>([](const double& v) {
             return (v > 1 && v <= 1e6) ? "" : "must be in (1, 1e6]";
           }));
  ar.Field("hold", s.hold, InRange(0.0, 600.0));
}

template <class Ar>
void Describe(Ar& ar, PlannerSpec& p) {
  ar.Field("mode", p.mode, OneOf({"none", "targets", "auto"}));
  ar.Elements("targets", p.targets, NonNegative());
  ar.Field("switch_threshold", p.switch_threshold, PositiveAtMost(1.0));
}

// A check of an optional key: null passes (the preset's value), a value must pass `c`.
template <class T>
yamlio::Check<std::optional<T>> Opt(yamlio::Check<T> c) {
  return [c](const std::optional<T>& v) { return v ? c(*v) : std::string(); };
}

template <class Ar>
void Describe(Ar& ar, TrackingFitSpec& f) {
  ar.Field("gamma_matched", f.gamma_matched, Opt(PositiveAtMost(1e3)));
  ar.Field("gamma_other", f.gamma_other, Opt(PositiveAtMost(1e3)));
  ar.Field("data_weight", f.data_weight, Opt(PositiveAtMost(1e3)));
  ar.Field("max_iterations", f.max_iterations, Opt(IntInRange(1, 1000)));
  ar.Field("tolerance", f.tolerance, Opt(PositiveAtMost(1.0)));
  ar.Field("energy_tolerance", f.energy_tolerance, Opt(InRange(0.0, 1.0)));
  ar.Field("anderson_depth", f.anderson_depth, Opt(IntInRange(0, 20)));
}

template <class Ar>
void Describe(Ar& ar, TrackingIcpSpec& i) {
  ar.Field("metric", i.metric, Opt(OneOf({"point_to_plane", "point_to_point"})));
  ar.Field("point_weight", i.point_weight, Opt(InRange(0.0, 1e3)));
  ar.Field("max_iterations", i.max_iterations, Opt(IntInRange(1, 1000)));
  ar.Field("tolerance", i.tolerance, Opt(PositiveAtMost(1.0)));
  ar.Field("with_known_nodes", i.with_known_nodes);
}

template <class Ar>
void Describe(Ar& ar, TrackingMatchSpec& m) {
  ar.Field("two_way", m.two_way);
  ar.Field("max_distance", m.max_distance, Opt(PositiveAtMost(1.0)));
}

template <class Ar>
void Describe(Ar& ar, TrackingRecoverySpec& r) {
  ar.Field("enabled", r.enabled);
  ar.Field("max_frames", r.max_frames, Opt(IntInRange(1, 10000)));
  ar.Field("min_frames", r.min_frames, Opt(IntInRange(1, 10000)));
  ar.Field("max_passes", r.max_passes, Opt(IntInRange(1, 100)));
  ar.Field("icp_iterations", r.icp_iterations, Opt(IntInRange(1, 1000)));
  ar.Field("icp_point_weight", r.icp_point_weight, Opt(InRange(0.0, 1e3)));
  ar.Field("rigid_only", r.rigid_only);
  ar.Field("crop_margin", r.crop_margin, Opt(InRange(0.0, 1.0)));
  ar.Field("fit_margin", r.fit_margin, Opt(InRange(0.0, 1.0)));
  ar.Field("min_motion", r.min_motion, Opt(InRange(0.0, 1.0)));
  ar.Field("settle_motion", r.settle_motion, Opt(InRange(0.0, 1.0)));
}

template <class Ar>
void Describe(Ar& ar, TrackingSpec& t) {
  ar.Field("weights", t.weights, OneOf({"auto", "paper", "camera", "linear"}));
  ar.Field("linear_correspondence_rounds", t.linear_correspondence_rounds, IntInRange(1, 20));
  ar.Field("correspondence_rounds", t.correspondence_rounds, Opt(IntInRange(1, 20)));
  ar.Field("crop_margin", t.crop_margin, Opt(InRange(0.0, 1.0)));
  ar.Field("fit", t.fit);
  ar.Field("icp", t.icp);
  ar.Field("correspondences", t.correspondences);
  ar.Field("recovery", t.recovery);
}

template <class Ar>
void Describe(Ar& ar, ControllerSpec& c) {
  ar.Field("name", c.name, OneOf(ControllerNames()));
  ar.Field("script", c.script);
  ar.Field("class", c.class_name);
  ar.Field("options", c.options);  // keys and values: Validate (they depend on the name)
}

template <class Ar>
void Describe(Ar& ar, Scenario& s) {
  ar.Field("name", s.name);
  ar.Field("description", s.description);
  ar.Field("seed", s.seed);
  ar.Field("object", s.object);
  ar.Field("lattice", s.lattice);
  ar.Field("grippers", s.grippers);
  ar.Field("desired_path", s.desired_path);
  ar.Field("initial_path", s.initial_path);
  ar.Field("servo", s.servo);
  ar.Field("camera", s.camera);
  ar.Field("table", s.table);
  ar.Field("sim", s.sim);
  ar.Field("stop", s.stop);
  ar.Field("planner", s.planner);
  ar.Field("tracking", s.tracking);
  ar.Field("controller", s.controller);
}

namespace {

template <class T>
[[noreturn]] void Bad(const std::string& file, const std::string& path, const T& value, const std::string& expected) {
  throw std::invalid_argument(fmt::format("{}: {} = {}: {}", file, path, value, expected));
}

std::string V3(const Vec3d& v) { return fmt::format("[{}, {}, {}]", v[0], v[1], v[2]); }

double Norm(const Vec3d& a) { return std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]); }

// Splits "a.b[2].c" / "a.b.2.c" into components.
std::vector<std::string> SplitPath(const std::string& path) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : path) {
    if (c == '.' || c == '[' || c == ']') {
      if (!cur.empty()) out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  if (!cur.empty()) out.push_back(cur);
  return out;
}

void ApplyOverride(YAML::Node root, const Override& o, const std::string& file) {
  const std::string where = fmt::format("{}: --set {}={}", file, o.path, o.value);
  std::vector<std::string> parts = SplitPath(o.path);
  if (parts.empty()) throw std::invalid_argument(where + ": empty key path");
  YAML::Node value;
  try {
    value = YAML::Load(o.value);
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument(where + ": value is not valid YAML: " + e.msg);
  }
  YAML::Node cur = root;
  for (size_t i = 0; i < parts.size(); ++i) {
    const std::string& p = parts[i];
    const bool last = i + 1 == parts.size();
    if (cur.IsSequence()) {
      size_t idx = 0;
      try {
        idx = std::stoul(p);
      } catch (...) {
        throw std::invalid_argument(where + ": '" + p + "' must be a list index");
      }
      if (idx >= cur.size())
        throw std::invalid_argument(fmt::format("{}: index {} out of range (list has {})", where, idx, cur.size()));
      if (last) {
        cur[idx] = value;
        return;
      }
      YAML::Node next = cur[idx];
      cur.reset(next);
    } else {
      if (!cur.IsMap() && !cur.IsNull() && cur.IsDefined())
        throw std::invalid_argument(where + ": '" + p + "' is below a scalar");
      if (last) {
        cur[p] = value;
        return;
      }
      YAML::Node next = cur[p];
      if (!next.IsDefined() || next.IsNull()) {
        cur[p] = YAML::Node(YAML::NodeType::Map);
        next = cur[p];
      }
      cur.reset(next);
    }
  }
}

}  // namespace

int EditDistance(const std::string& a, const std::string& b) { return yamlio::EditDistanceImpl(a, b); }

namespace yamlio {
int EditDistanceImpl(const std::string& a, const std::string& b) {
  std::vector<int> prev(b.size() + 1), cur(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) prev[j] = static_cast<int>(j);
  for (size_t i = 1; i <= a.size(); ++i) {
    cur[0] = static_cast<int>(i);
    for (size_t j = 1; j <= b.size(); ++j)
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}
}  // namespace yamlio

Override ParseOverride(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0)
    throw std::invalid_argument("--set " + text + ": expected key.path=value");
  const std::string path = text.substr(0, eq);
  // Every component named: "servo..gain" or ".servo.gain" must not silently mean servo.gain.
  bool empty_part = path.front() == '.' || path.back() == '.' || path.find("..") != std::string::npos ||
                    path.find(".[") != std::string::npos || path.find("[]") != std::string::npos;
  for (char c : path) empty_part = empty_part || std::isspace(static_cast<unsigned char>(c));
  if (empty_part)
    throw std::invalid_argument(fmt::format("--set {}: key path '{}' has an empty or blank component; expected "
                                            "names joined by '.' (indices as [i]), e.g. servo.gain=0.5",
                                            text, path));
  return {path, text.substr(eq + 1)};
}

int Scenario::MaxServoSteps() const {
  if (stop.max_steps > 0) return stop.max_steps;
  return std::max(1, static_cast<int>(std::lround(stop.duration * sim.control_rate)));
}

void Scenario::Validate(const std::string& file) const {
  if (name.empty() || name.find_first_of("/\\") != std::string::npos || name == "." || name == "..")
    Bad(file, "name", fmt::format("'{}'", name), "must be a non-empty file name (no '/')");
  if (grippers.empty()) Bad(file, "grippers", "[]", "at least one gripper is needed");
  if (grippers.size() > 16) Bad(file, "grippers", fmt::format("<{} grippers>", grippers.size()), "at most 16 grippers");
  if (object.position)
    for (int k = 0; k < 3; ++k)
      if (std::abs((*object.position)[k]) > 100)
        Bad(file, fmt::format("object.position[{}]", k), (*object.position)[k], "must be in [-100, 100] m");
  for (size_t i = 0; i < grippers.size(); ++i) {
    const GripperSpec& g = grippers[i];
    if (g.name.empty()) Bad(file, fmt::format("grippers[{}].name", i), "''", "must be non-empty");
    // Grasp points must lie on the object: within half its extent (+ the grasp radius and 1 cm)
    // along x and y of O, wherever the extent is known (explicit size, or the resolved one).
    auto check_point = [&](const Vec3d& p, const std::string& key) {
      for (int k = 0; k < 3; ++k)
        if (std::abs(p[k]) > 10) Bad(file, fmt::format("{}[{}]", key, k), p[k], "must be in [-10, 10] m");
      for (int k = 0; k < 2; ++k) {
        const double lim = 0.5 * object.size[k] + g.radius + 0.01;
        if (object.size[k] > 0 && std::abs(p[k]) > lim)
          Bad(file, fmt::format("{}[{}]", key, k), p[k],
              fmt::format("must be within the object's extent: |{}| <= {} m (object.size[{}] / 2 + radius + 0.01)",
                          "xy"[k], lim, k));
      }
    };
    check_point(g.grasp, fmt::format("grippers[{}].grasp", i));
    if (g.regrasp) check_point(*g.regrasp, fmt::format("grippers[{}].regrasp", i));
  }
  for (size_t i = 0; i < grippers.size(); ++i)
    for (size_t j = 0; j < i; ++j)
      if (grippers[i].name == grippers[j].name)
        Bad(file, fmt::format("grippers[{}].name", i), grippers[i].name, "gripper names must be unique");
  auto check_path = [&](const PathSpec& p, const std::string& key) {
    if (p.segments.size() > 1000)
      Bad(file, key + ".segments", fmt::format("<{} segments>", p.segments.size()), "at most 1000 segments");
    for (size_t s = 0; s < p.segments.size(); ++s)
      if (p.segments[s].grippers.size() > grippers.size())
        Bad(file, fmt::format("{}.segments[{}].grippers", key, s), p.segments[s].grippers.size(),
            fmt::format("at most one move per gripper ({})", grippers.size()));
  };
  check_path(desired_path, "desired_path");
  check_path(initial_path, "initial_path");
  double total = desired_path.settle + initial_path.settle;
  for (const auto* p : {&desired_path, &initial_path})
    for (const auto& seg : p->segments) total += seg.duration;
  if (total > 3600) Bad(file, "desired_path + initial_path", fmt::format("{} s", total), "total path time must be <= 3600 s");
  if (desired_path.from != "rest") Bad(file, "desired_path.from", desired_path.from, "the desired path starts from rest");
  bool regrasp = false;
  for (const auto& g : grippers) regrasp = regrasp || g.regrasp.has_value();
  if (regrasp && initial_path.from != "rest")
    Bad(file, "initial_path.from", initial_path.from, "must be 'rest' when a gripper has a regrasp point");

  const RegionSpec& r = servo.region;
  if (r.kind != "sections" && !r.sections.empty())
    Bad(file, "servo.region.sections", fmt::format("<{} entries>", r.sections.size()),
        fmt::format("only used with kind 'sections', but kind is '{}'", r.kind));
  if (r.kind != "nodes" && !r.nodes.empty())
    Bad(file, "servo.region.nodes", fmt::format("<{} entries>", r.nodes.size()),
        fmt::format("only used with kind 'nodes', but kind is '{}'", r.kind));
  bool any_gain = false;
  for (double a : servo.axis_gains) any_gain = any_gain || a > 0;
  if (!any_gain) Bad(file, "servo.axis_gains", "[0, 0, 0, 0, 0, 0]", "at least one axis gain must be > 0");
  if (r.kind == "sections") {
    if (r.sections.empty()) Bad(file, "servo.region.sections", "[]", "list the 1-based sections to servo");
    for (size_t i = 0; i < r.sections.size(); ++i)
      if (r.sections[i] > r.of)
        Bad(file, fmt::format("servo.region.sections[{}]", i), r.sections[i], fmt::format("must be <= of ({})", r.of));
  }
  if (r.kind == "nodes" && r.nodes.empty()) Bad(file, "servo.region.nodes", "[]", "list the lattice nodes to servo");
  const int nodes = lattice.nodes[0] * lattice.nodes[1] * lattice.nodes[2];
  for (size_t i = 0; i < r.nodes.size(); ++i) {
    if (r.nodes[i] >= nodes)
      Bad(file, fmt::format("servo.region.nodes[{}]", i), r.nodes[i], fmt::format("must be < {} lattice nodes", nodes));
    for (size_t j = 0; j < i; ++j)
      if (r.nodes[j] == r.nodes[i])
        Bad(file, fmt::format("servo.region.nodes[{}]", i), r.nodes[i],
            fmt::format("duplicate of servo.region.nodes[{}]: list each lattice node once", j));
  }

  const auto& c = camera;
  const Vec3d d = {c.target[0] - c.eye[0], c.target[1] - c.eye[1], c.target[2] - c.eye[2]};
  if (Norm(d) < 1e-6) Bad(file, "camera.target", V3(c.target), "must differ from camera.eye");
  if (Norm(c.up) < 1e-9) Bad(file, "camera.up", V3(c.up), "must be non-zero");
  const Vec3d cr = {d[1] * c.up[2] - d[2] * c.up[1], d[2] * c.up[0] - d[0] * c.up[2], d[0] * c.up[1] - d[1] * c.up[0]};
  if (Norm(cr) < 1e-6 * Norm(d) * Norm(c.up)) Bad(file, "camera.up", V3(c.up), "must not be parallel to the view direction");
  if (!(c.intrinsics.near < c.intrinsics.far))
    Bad(file, "camera.intrinsics.near", c.intrinsics.near, fmt::format("must be < far ({})", c.intrinsics.far));
  if (c.intrinsics.cx < 0 || c.intrinsics.cx > c.intrinsics.width)
    Bad(file, "camera.intrinsics.cx", c.intrinsics.cx, fmt::format("must be in [0, width = {}] px", c.intrinsics.width));
  if (c.intrinsics.cy < 0 || c.intrinsics.cy > c.intrinsics.height)
    Bad(file, "camera.intrinsics.cy", c.intrinsics.cy, fmt::format("must be in [0, height = {}] px", c.intrinsics.height));
  if (sim.dt * sim.control_rate > 1 + 1e-9)
    Bad(file, "sim.dt", sim.dt, fmt::format("must be <= 1 / sim.control_rate ({} s): one sim step per frame at least",
                                            1.0 / sim.control_rate));

  if (planner.mode == "none" && !planner.targets.empty())
    Bad(file, "planner.targets", fmt::format("<{} entries>", planner.targets.size()),
        "only used with planner.mode 'targets' or 'auto', but mode is 'none'");
  if (planner.targets.size() > 100)
    Bad(file, "planner.targets", fmt::format("<{} entries>", planner.targets.size()), "at most 100 targets");

  if (planner.mode == "targets" && planner.targets.empty())
    Bad(file, "planner.targets", "[]", "mode 'targets' needs at least one time along the initial path");
  double initial_len = 0;
  for (const auto& s : initial_path.segments) initial_len += s.duration;
  for (size_t i = 0; i < planner.targets.size(); ++i)
    if (planner.targets[i] > initial_len + 1e-9)
      Bad(file, fmt::format("planner.targets[{}]", i), planner.targets[i],
          fmt::format("must be within the initial path's {} s", initial_len));
  ValidateController(file);
  if (planner.switch_threshold < stop.threshold)
    Bad(file, "planner.switch_threshold", planner.switch_threshold,
        fmt::format("must be >= stop.threshold ({})", stop.threshold));
}

void Scenario::ValidateController(const std::string& file) const {
  const ControllerEntry& e = FindController(controller.name);
  const bool python = controller.name == "python";
  if (python && controller.script.empty())
    Bad(file, "controller.script", "''", "the python controller needs the path of a .py file");
  if (!python && !controller.script.empty())
    Bad(file, "controller.script", controller.script, "only used with controller.name python");
  const std::vector<ControllerOption> options = e.options ? e.options() : std::vector<ControllerOption>{};
  for (const auto& [key, value] : controller.options) {
    const ControllerOption* opt = nullptr;
    for (const auto& o : options)
      if (o.key == key) opt = &o;
    if (!opt) {
      if (e.open_options) continue;
      std::string known;
      for (const auto& o : options) known += " " + o.key;
      Bad(file, "controller.options." + key, value,
          fmt::format("unknown option of controller '{}' (its options:{})", e.name, known.empty() ? " none" : known));
    }
    if (opt->lo <= opt->hi) {
      double v = 0;
      size_t used = 0;
      try {
        v = std::stod(value, &used);
      } catch (...) {
        used = 0;
      }
      if (used != value.size() || !std::isfinite(v))
        Bad(file, "controller.options." + key, value, "expected a finite number");
      if (v < opt->lo || v > opt->hi)
        Bad(file, "controller.options." + key, value, fmt::format("must be in [{}, {}]", opt->lo, opt->hi));
    }
  }
}

void FillControllerDefaults(Scenario* s) {
  const ControllerEntry& e = FindController(s->controller.name);
  if (!e.options) return;
  for (const auto& o : e.options())
    if (!s->controller.options.count(o.key)) s->controller.options[o.key] = o.default_value;
}

Scenario ParseScenario(const std::string& yaml_text, const std::string& file, const std::vector<Override>& overrides) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::ParserException& e) {
    throw std::invalid_argument(
        fmt::format("{}:{}:{}: malformed YAML: {}", file, e.mark.line + 1, e.mark.column + 1, e.msg));
  }
  if (!root.IsDefined() || root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
  for (const auto& o : overrides) ApplyOverride(root, o, file);
  Scenario s;
  try {
    yamlio::Reader::ReadStruct(file, root, "", s);
  } catch (const YAML::Exception& e) {  // e.g. a non-scalar map key
    throw std::invalid_argument(fmt::format("{}:{}:{}: {}", file, e.mark.line + 1, e.mark.column + 1, e.msg));
  }
  s.Validate(file);
  FillControllerDefaults(&s);
  return s;
}

Scenario LoadScenario(const std::string& file, const std::vector<Override>& overrides) {
  std::ifstream in(file);
  if (!in) throw std::invalid_argument(file + ": cannot open scenario file");
  std::stringstream ss;
  ss << in.rdbuf();
  return ParseScenario(ss.str(), file, overrides);
}

namespace {
// "FILE: rest" -> "rest" (messages of LoadScenario start with the file they were read from).
std::string WithoutPrefix(const std::string& msg, const std::string& file) {
  const std::string p = file + ": ";
  return msg.rfind(p, 0) == 0 ? msg.substr(p.size()) : msg;
}

}  // namespace

Scenario LoadScenarioWithSources(const std::string& path, const std::vector<SourcedOverride>& overrides) {
  std::vector<Override> all;
  for (const auto& o : overrides) all.push_back(ParseOverride(o.text));
  try {
    return LoadScenario(path, all);
  } catch (const std::invalid_argument& whole) {
    // The file alone fails: its own error. Otherwise name the first override that breaks it.
    LoadScenario(path, {});
    std::vector<Override> prefix;
    for (size_t i = 0; i < overrides.size(); ++i) {
      prefix.push_back(all[i]);
      try {
        LoadScenario(path, prefix);
      } catch (const std::invalid_argument& e) {
        std::string rest = WithoutPrefix(e.what(), path);
        const std::string self = "--set " + all[i].path + "=" + all[i].value + ": ";
        if (rest.rfind(self, 0) == 0) rest = rest.substr(self.size());
        throw std::invalid_argument(
            fmt::format("{} {}: {} (scenario {})", overrides[i].source, overrides[i].text, rest, path));
      }
    }
    throw;
  }
}

std::string ToYaml(const Scenario& scenario) {
  YAML::Node n = yamlio::Writer::Encode(scenario);
  YAML::Emitter e;
  e << n;
  return std::string(e.c_str()) + "\n";
}

}  // namespace sb::bench
