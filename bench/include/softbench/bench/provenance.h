#pragma once
/// Provenance of a run: what built it, where and when it ran.
#include <nlohmann/json.hpp>
#include <string>

namespace sb::bench {

struct Provenance {
  std::string softbench_version;  ///< project version from CMake
  std::string git_sha;            ///< the commit the binary was BUILT from (= build_git_sha)
  bool git_dirty = false;         ///< the build compiled uncommitted changes (= build_git_dirty)
  std::string build_git_sha;      ///< HEAD when the binary was built ("unknown" outside git)
  bool build_git_dirty = false;   ///< the build compiled uncommitted changes
  /// The source checkout's HEAD when the run started ("" when git is unavailable): differs
  /// from git_sha when commits were made after the build (then the binary is stale).
  std::string source_head_sha;
  std::string host;               ///< hostname
  std::string cpu_model;          ///< /proc/cpuinfo "model name"
  int cpu_count = 0;              ///< hardware threads
  std::string compiler;           ///< e.g. "GNU 12.2.0"
  std::string build_type;         ///< CMAKE_BUILD_TYPE
  std::string start_time_utc;     ///< ISO 8601, e.g. "2026-12-12T15:40:00Z"
};

/// Collects the provenance now (runs `git` in the source directory; cheap, once per run).
Provenance CollectProvenance();
nlohmann::json ToJson(const Provenance& p);
/// `softbench --version`: "softbench <version> (git <build sha>[, dirty build], <build type>, <compiler>)".
std::string VersionString();
/// UTC now as ISO 8601.
std::string UtcNowIso();
/// Directory holding assets/ (the source tree, baked at configure time; overridable with the
/// SOFTBENCH_ASSETS environment variable).
std::string AssetsDir();

}  // namespace sb::bench
