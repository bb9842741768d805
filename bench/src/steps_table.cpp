#include "steps_table.h"

#include <algorithm>
#include <stdexcept>

#include <fmt/format.h>

#include "softbench/bench/results_io.h"

namespace sb::bench {

namespace {
const char* kBase[] = {"time_s", "phase", "shape_rmse_m", "estimate_rmse_m", "tracking_rmse_m", "gripper_v_max_mps",
                       "gripper_w_max_radps", "controller_status", "sim_status", "ms_sim", "ms_render", "ms_observe",
                       "ms_act"};
const char* kGripper[] = {"x", "y", "z", "qw", "qx", "qy", "qz", "vx", "vy", "vz", "wx", "wy", "wz"};

std::string Cell(double v) { return CsvTable::Cell(v); }
std::string Cell(const std::string& v) { return CsvTable::Cell(v); }
bool PlainName(const std::string& n) {
  return !n.empty() && std::all_of(n.begin(), n.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_';
  });
}
}  // namespace

std::vector<std::string> StepsTable::BaseColumns() const {
  std::vector<std::string> h(std::begin(kBase), std::end(kBase));
  for (int g = 0; g < grippers_; ++g)
    for (const char* c : kGripper) h.push_back(fmt::format("g{}_{}", g, c));
  return h;
}

int StepsTable::Column(const std::string& name) {
  for (size_t i = 0; i < extra_.size(); ++i)
    if (extra_[i] == name) return static_cast<int>(i);
  if (!PlainName(name))
    throw std::invalid_argument(fmt::format("controller diagnostic '{}': names are [a-z0-9_]", name));
  for (const auto& b : BaseColumns())
    if (b == name) throw std::invalid_argument(fmt::format("controller diagnostic '{}': a bench column of that name exists", name));
  extra_.push_back(name);
  return static_cast<int>(extra_.size()) - 1;
}

void StepsTable::Add(StepRow r) {
  std::vector<std::string> c;
  c.push_back(Cell(r.time));
  c.push_back(Cell(r.phase));
  for (double v : {r.shape_rmse, r.estimate_rmse, r.tracking_rmse, r.v_max, r.w_max}) c.push_back(Cell(v));
  c.push_back(Cell(r.controller_status));
  c.push_back(Cell(r.sim_status));
  for (double v : {r.ms_sim, r.ms_render, r.ms_observe, r.ms_act}) c.push_back(Cell(v));
  for (int g = 0; g < grippers_; ++g) {
    if (g < static_cast<int>(r.X_WG.size())) {
      const Vec3 p = r.X_WG[g].translation();
      const Eigen::Quaterniond q(r.X_WG[g].linear());
      for (double v : {p.x(), p.y(), p.z(), q.w(), q.x(), q.y(), q.z()}) c.push_back(Cell(v));
    } else {
      for (int k = 0; k < 7; ++k) c.emplace_back();
    }
    const Twist t = g < static_cast<int>(r.twists.size()) ? r.twists[g] : Twist{};
    for (double v : {t.v.x(), t.v.y(), t.v.z(), t.w.x(), t.w.y(), t.w.z()}) c.push_back(Cell(v));
  }
  const size_t base = c.size();
  auto put = [&](const std::string& name, std::string cell) {
    const size_t k = base + Column(name);
    if (c.size() <= k) c.resize(k + 1);
    c[k] = std::move(cell);
  };
  for (const auto& [n, v] : r.diagnostics.values) put(n, Cell(v));
  for (const auto& [n, v] : r.diagnostics.labels) put(n, Cell(v));
  rows_.push_back(std::move(c));
}

std::string StepsTable::Text() const {
  std::vector<std::string> h = BaseColumns();
  h.insert(h.end(), extra_.begin(), extra_.end());
  std::string out;
  for (size_t i = 0; i < h.size(); ++i) out += (i ? "," : "") + h[i];
  out += "\n";
  for (const auto& r : rows_) {
    for (size_t i = 0; i < h.size(); ++i) {
      if (i) out += ",";
      if (i < r.size()) out += r[i];
    }
    out += "\n";
  }
  return out;
}

void StepsTable::Write(const std::string& path) const { WriteFileAtomic(path, Text()); }

}  // namespace sb::bench
