// Scenario schema: one Describe() per struct lists every key with its check; the YAML reader
// and writer in yaml_archive.h both walk it.
#include "softbench/bench/scenario.h"

#include <fstream>
#include <sstream>

#include "yaml_archive.h"

namespace sb::bench {

using yamlio::InRange;
using yamlio::IntAtLeast;
using yamlio::NonNegative;
using yamlio::OneOf;
using yamlio::Positive;

const std::vector<std::string>& ObjectKinds() {
  static const std::vector<std::string> k = {"rope", "string", "cloth", "paper", "foam_block",
                                             "shoe_sole", "foam_cylinder", "convoluted_foam"};
  return k;
}

template <class Ar>
void Describe(Ar& ar, StiffnessSpec& s) {
  ar.Field("youngs_modulus", s.youngs_modulus, NonNegative());
  ar.Field("poisson", s.poisson, yamlio::Check<double>([](const double& v) {
             return (v >= 0 && v < 0.5) ? "" : "must be in [0, 0.5)";
           }));
  ar.Field("stretch", s.stretch, NonNegative());
  ar.Field("bending", s.bending);
}

template <class Ar>
void Describe(Ar& ar, ObjectSpec& o) {
  ar.Field("kind", o.kind, OneOf(ObjectKinds()));
  ar.Field("stiffness", o.stiffness);
  ar.Field("density", o.density, NonNegative());
  ar.Field("mass", o.mass, NonNegative());
  ar.Field("mass_damping", o.mass_damping);
  ar.Elements("resolution", o.resolution, IntAtLeast(0));
  ar.Elements("size", o.size, NonNegative());
  ar.Field("position", o.position);
  ar.Field("rpy", o.rpy);
  ar.Field("surface_samples", o.surface_samples, IntAtLeast(4));
  ar.Field("surface_facing", o.surface_facing, OneOf({"all", "up"}));
}

template <class Ar>
void Describe(Ar& ar, LatticeSpec& l) {
  ar.Elements("nodes", l.nodes, IntAtLeast(2));
  ar.Field("margin", l.margin, NonNegative());
  ar.Field("weights", l.weights, OneOf({"uniform", "cotangent"}));
  ar.Field("prune_empty_cells", l.prune_empty_cells);
}

template <class Ar>
void Describe(Ar& ar, GripperSpec& g) {
  ar.Field("name", g.name);
  ar.Field("grasp", g.grasp);
  ar.Field("regrasp", g.regrasp);
  ar.Field("radius", g.radius, Positive());
  ar.Field("k_nearest", g.k_nearest, IntAtLeast(0));
}

template <class Ar>
void Describe(Ar& ar, GripperMove& m) {
  ar.Field("translate", m.translate);
  ar.Field("rotate", m.rotate);
}

template <class Ar>
void Describe(Ar& ar, PathSegment& s) {
  ar.Field("duration", s.duration, Positive());
  ar.Field("grippers", s.grippers);
}

template <class Ar>
void Describe(Ar& ar, PathSpec& p) {
  ar.Field("from", p.from, OneOf({"rest", "previous"}));
  ar.Field("segments", p.segments);
  ar.Field("settle", p.settle, NonNegative());
}

template <class Ar>
void Describe(Ar& ar, RegionSpec& r) {
  ar.Field("kind", r.kind, OneOf({"full", "sections", "quarter", "outer_surface", "nodes"}));
  ar.Field("axis", r.axis, yamlio::Check<int>([](const int& v) { return (v >= 0 && v <= 2) ? "" : "must be 0, 1 or 2"; }));
  ar.Field("of", r.of, IntAtLeast(1));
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
  ar.Field("jacobian", s.jacobian, OneOf({"paper", "exact", "numeric", "laplacian", "diminishing-rigidity", "sim"}));
  ar.Field("gain", s.gain, Positive());
  ar.Elements("axis_gains", s.axis_gains, NonNegative());
  ar.Field("ramp", s.ramp, NonNegative());
  ar.Field("max_linear_speed", s.max_linear_speed, Positive());
  ar.Field("max_angular_speed", s.max_angular_speed, Positive());
  ar.Field("damping", s.damping, NonNegative());
}

template <class Ar>
void Describe(Ar& ar, NoiseSpec& n) {
  ar.Field("enabled", n.enabled);
  ar.Field("scale", n.scale, NonNegative());
  ar.Field("dropout", n.dropout, InRange(0.0, 0.9));
}

template <class Ar>
void Describe(Ar& ar, IntrinsicsSpec& i) {
  ar.Field("width", i.width, IntAtLeast(8));
  ar.Field("height", i.height, IntAtLeast(8));
  ar.Field("fx", i.fx, Positive());
  ar.Field("fy", i.fy, Positive());
  ar.Field("cx", i.cx);
  ar.Field("cy", i.cy);
  ar.Field("near", i.near, Positive());
  ar.Field("far", i.far, Positive());
}

template <class Ar>
void Describe(Ar& ar, CameraSpec& c) {
  ar.Field("eye", c.eye);
  ar.Field("target", c.target);
  ar.Field("up", c.up);
  ar.Field("intrinsics", c.intrinsics);
  ar.Field("noise", c.noise);
}

template <class Ar>
void Describe(Ar& ar, TableSpec& t) {
  ar.Field("enabled", t.enabled);
  ar.Field("height", t.height);
  ar.Field("friction", t.friction, NonNegative());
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
  ar.Field("duration", s.duration, Positive());
  ar.Field("max_steps", s.max_steps, IntAtLeast(0));
  ar.Field("threshold", s.threshold, Positive());
  ar.Field("stall_window", s.stall_window, Positive());
  ar.Field("stall_ratio", s.stall_ratio, InRange(0.0, 1.0));
  ar.Field("diverge_factor", s.diverge_factor, yamlio::Check<double>([](const double& v) {
             return v > 1 ? "" : "must be > 1";
           }));
}

template <class Ar>
void Describe(Ar& ar, PlannerSpec& p) {
  ar.Field("mode", p.mode, OneOf({"none", "targets", "auto"}));
  ar.Elements("targets", p.targets, NonNegative());
  ar.Field("switch_threshold", p.switch_threshold, Positive());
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
  return {text.substr(0, eq), text.substr(eq + 1)};
}

int Scenario::MaxServoSteps() const {
  if (stop.max_steps > 0) return stop.max_steps;
  return std::max(1, static_cast<int>(std::lround(stop.duration * sim.control_rate)));
}

void Scenario::Validate(const std::string& file) const {
  if (grippers.empty()) Bad(file, "grippers", "[]", "at least one gripper is needed");
  for (size_t i = 0; i < grippers.size(); ++i)
    for (size_t j = 0; j < i; ++j)
      if (grippers[i].name == grippers[j].name)
        Bad(file, fmt::format("grippers[{}].name", i), grippers[i].name, "gripper names must be unique");
  auto check_path = [&](const PathSpec& p, const std::string& key) {
    for (size_t s = 0; s < p.segments.size(); ++s)
      if (p.segments[s].grippers.size() > grippers.size())
        Bad(file, fmt::format("{}.segments[{}].grippers", key, s), p.segments[s].grippers.size(),
            fmt::format("at most one move per gripper ({})", grippers.size()));
  };
  check_path(desired_path, "desired_path");
  check_path(initial_path, "initial_path");
  if (desired_path.from != "rest") Bad(file, "desired_path.from", desired_path.from, "the desired path starts from rest");
  bool regrasp = false;
  for (const auto& g : grippers) regrasp = regrasp || g.regrasp.has_value();
  if (regrasp && initial_path.from != "rest")
    Bad(file, "initial_path.from", initial_path.from, "must be 'rest' when a gripper has a regrasp point");

  const RegionSpec& r = servo.region;
  if (r.kind == "sections") {
    if (r.sections.empty()) Bad(file, "servo.region.sections", "[]", "list the 1-based sections to servo");
    for (size_t i = 0; i < r.sections.size(); ++i)
      if (r.sections[i] > r.of)
        Bad(file, fmt::format("servo.region.sections[{}]", i), r.sections[i], fmt::format("must be <= of ({})", r.of));
  }
  if (r.kind == "nodes" && r.nodes.empty()) Bad(file, "servo.region.nodes", "[]", "list the lattice nodes to servo");
  const int nodes = lattice.nodes[0] * lattice.nodes[1] * lattice.nodes[2];
  for (size_t i = 0; i < r.nodes.size(); ++i)
    if (r.nodes[i] >= nodes)
      Bad(file, fmt::format("servo.region.nodes[{}]", i), r.nodes[i], fmt::format("must be < {} lattice nodes", nodes));

  const auto& c = camera;
  const Vec3d d = {c.target[0] - c.eye[0], c.target[1] - c.eye[1], c.target[2] - c.eye[2]};
  if (Norm(d) < 1e-6) Bad(file, "camera.target", V3(c.target), "must differ from camera.eye");
  if (Norm(c.up) < 1e-9) Bad(file, "camera.up", V3(c.up), "must be non-zero");
  const Vec3d cr = {d[1] * c.up[2] - d[2] * c.up[1], d[2] * c.up[0] - d[0] * c.up[2], d[0] * c.up[1] - d[1] * c.up[0]};
  if (Norm(cr) < 1e-6 * Norm(d) * Norm(c.up)) Bad(file, "camera.up", V3(c.up), "must not be parallel to the view direction");
  if (!(c.intrinsics.near < c.intrinsics.far))
    Bad(file, "camera.intrinsics.near", c.intrinsics.near, fmt::format("must be < far ({})", c.intrinsics.far));

  if (planner.mode == "targets" && planner.targets.empty())
    Bad(file, "planner.targets", "[]", "mode 'targets' needs at least one time along the initial path");
  double initial_len = 0;
  for (const auto& s : initial_path.segments) initial_len += s.duration;
  for (size_t i = 0; i < planner.targets.size(); ++i)
    if (planner.targets[i] > initial_len + 1e-9)
      Bad(file, fmt::format("planner.targets[{}]", i), planner.targets[i],
          fmt::format("must be within the initial path's {} s", initial_len));
  if (planner.switch_threshold < stop.threshold)
    Bad(file, "planner.switch_threshold", planner.switch_threshold,
        fmt::format("must be >= stop.threshold ({})", stop.threshold));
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
  return s;
}

Scenario LoadScenario(const std::string& file, const std::vector<Override>& overrides) {
  std::ifstream in(file);
  if (!in) throw std::invalid_argument(file + ": cannot open scenario file");
  std::stringstream ss;
  ss << in.rdbuf();
  return ParseScenario(ss.str(), file, overrides);
}

std::string ToYaml(const Scenario& scenario) {
  YAML::Node n = yamlio::Writer::Encode(scenario);
  YAML::Emitter e;
  e << n;
  return std::string(e.c_str()) + "\n";
}

}  // namespace sb::bench
