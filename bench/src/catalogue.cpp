#include "softbench/bench/catalogue.h"

#include <algorithm>
#include <filesystem>
#include <stdexcept>

#include <yaml-cpp/yaml.h>

#include "softbench/bench/provenance.h"
#include "softbench/bench/scenario.h"

namespace sb::bench {
namespace fs = std::filesystem;
namespace {

// describe = false: names and paths only (resolving a name must not parse every file).
std::vector<CatalogueEntry> List(const std::string& sub, bool describe = true) {
  std::vector<CatalogueEntry> out;
  const fs::path dir = fs::path(AssetsDir()) / sub;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (!e.is_regular_file() || e.path().extension() != ".yaml") continue;
    CatalogueEntry c{e.path().stem().string(), fs::absolute(e.path()).string(), ""};
    if (describe) try {
      const YAML::Node n = YAML::LoadFile(c.path);
      if (n["description"] && n["description"].IsScalar()) {
        c.description = n["description"].Scalar();
        c.description = c.description.substr(0, c.description.find('\n'));
      }
    } catch (const std::exception&) {
      c.description = "(malformed file)";
    }
    out.push_back(c);
  }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.name < b.name; });
  return out;
}

std::string Resolve(const std::string& s, const std::vector<CatalogueEntry>& all, const char* what) {
  std::error_code ec;  // a name too long for a path is "not a file", not an exception
  if (fs::exists(s, ec)) return s;
  for (const auto& c : all)
    if (c.name == s) return c.path;
  std::string best;
  int best_d = 1 << 30;
  for (const auto& c : all) {
    const int d = EditDistance(s, c.name);
    if (d < best_d) best_d = d, best = c.name;
  }
  std::string msg = std::string(what) + " '" + s + "': no such file or shipped name";
  if (!best.empty() && best_d <= 2) msg += " (did you mean '" + best + "'?)";
  msg += "; see `softbench list`";
  throw std::invalid_argument(msg);
}

}  // namespace

std::vector<CatalogueEntry> ListScenarios() { return List("scenarios"); }
std::vector<CatalogueEntry> ListSuites() { return List("suites"); }
std::vector<CatalogueEntry> ListSweeps() { return List("sweeps"); }
std::vector<CatalogueEntry> ListJacobianStudies() { return List("jacobians"); }
std::string ResolveScenarioPath(const std::string& s) { return Resolve(s, List("scenarios", false), "scenario"); }
std::string ResolveSuitePath(const std::string& s) { return Resolve(s, List("suites", false), "suite"); }

}  // namespace sb::bench
