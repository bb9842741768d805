#include "softbench/bench/provenance.h"

#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <thread>

#include <fmt/format.h>

#include "build_info.h"  // generated: SOFTBENCH_BUILD_GIT_SHA, SOFTBENCH_BUILD_GIT_DIRTY

#ifndef SOFTBENCH_VERSION
#define SOFTBENCH_VERSION "unknown"
#endif
#ifndef SOFTBENCH_SOURCE_DIR
#define SOFTBENCH_SOURCE_DIR "."
#endif
#ifndef SOFTBENCH_BUILD_TYPE
#define SOFTBENCH_BUILD_TYPE "unknown"
#endif

namespace sb::bench {
namespace {

// Runs a command and returns its stdout without the trailing newline ("" on failure).
std::string Capture(const std::string& cmd) {
  std::string out;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return out;
  std::array<char, 256> buf{};
  while (std::fgets(buf.data(), buf.size(), p)) out += buf.data();
  const int rc = ::pclose(p);
  if (rc != 0) return {};
  while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
  return out;
}

std::string CpuModel() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) == 0) {
      const auto c = line.find(':');
      if (c != std::string::npos) return line.substr(c + 2);
    }
  }
  return "unknown";
}

}  // namespace

std::string UtcNowIso() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  ::gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

std::string AssetsDir() {
  if (const char* e = std::getenv("SOFTBENCH_ASSETS")) return e;
  return std::string(SOFTBENCH_SOURCE_DIR) + "/assets";
}

Provenance CollectProvenance() {
  Provenance p;
  p.softbench_version = SOFTBENCH_VERSION;
  const std::string src = SOFTBENCH_SOURCE_DIR;
  p.build_git_sha = SOFTBENCH_BUILD_GIT_SHA;
  p.build_git_dirty = SOFTBENCH_BUILD_GIT_DIRTY;
  // Results describe the binary that produced them: the checkout's HEAD at run time may hold
  // later commits than the build (a stale binary), so it is recorded separately.
  p.git_sha = p.build_git_sha;
  p.git_dirty = p.build_git_dirty;
  p.source_head_sha = Capture(fmt::format("git -C '{}' rev-parse HEAD 2>/dev/null", src));
  char host[256] = {0};
  ::gethostname(host, sizeof host - 1);
  p.host = host;
  p.cpu_model = CpuModel();
  p.cpu_count = static_cast<int>(std::thread::hardware_concurrency());
#if defined(__clang__)
  p.compiler = fmt::format("Clang {}.{}.{}", __clang_major__, __clang_minor__, __clang_patchlevel__);
#elif defined(__GNUC__)
  p.compiler = fmt::format("GNU {}.{}.{}", __GNUC__, __GNUC_MINOR__, __GNUC_PATCHLEVEL__);
#else
  p.compiler = "unknown";
#endif
  p.build_type = SOFTBENCH_BUILD_TYPE;
  p.start_time_utc = UtcNowIso();
  return p;
}

nlohmann::json ToJson(const Provenance& p) {
  return {{"softbench_version", p.softbench_version}, {"git_sha", p.git_sha},   {"git_dirty", p.git_dirty},
          {"build_git_sha", p.build_git_sha},         {"build_git_dirty", p.build_git_dirty},
          {"source_head_sha", p.source_head_sha},
          {"host", p.host},                           {"cpu_model", p.cpu_model}, {"cpu_count", p.cpu_count},
          {"compiler", p.compiler},                   {"build_type", p.build_type},
          {"start_time_utc", p.start_time_utc}};
}

std::string VersionString() {
  std::string compiler;
#if defined(__clang__)
  compiler = fmt::format("Clang {}.{}.{}", __clang_major__, __clang_minor__, __clang_patchlevel__);
#elif defined(__GNUC__)
  compiler = fmt::format("GNU {}.{}.{}", __GNUC__, __GNUC_MINOR__, __GNUC_PATCHLEVEL__);
#endif
  return fmt::format("softbench {} (git {}{}, {}, {})", SOFTBENCH_VERSION, SOFTBENCH_BUILD_GIT_SHA,
                     SOFTBENCH_BUILD_GIT_DIRTY ? ", dirty build" : "", SOFTBENCH_BUILD_TYPE, compiler);
}

}  // namespace sb::bench
