// libFuzzer target: the suite loader (LoadSuite reads a file, so each input is written to a
// private temp file under <tmp>/suites/, next to the shipped scenarios' relative layout).
// Contract: loads or throws std::invalid_argument; nothing else escapes, no crash, no hang.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include "softbench/bench/suite.h"

namespace {
std::string TempFile() {
  static const std::string path = [] {
    const auto dir = std::filesystem::temp_directory_path() / ("softbench-fuzz-suite-" + std::to_string(getpid())) / "suites";
    std::filesystem::create_directories(dir);
    return (dir / "fuzz.yaml").string();
  }();
  return path;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 64 * 1024) return -1;
  const std::string file = TempFile();
  {
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  try {
    const sb::bench::SuiteSpec s = sb::bench::LoadSuite(file);
    (void)s;
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
