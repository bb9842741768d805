// export.h's PCL-backed functions without PCL (CMake SOFTBENCH_WITH_PCL=OFF).
#include <stdexcept>

#include "softbench/render/export.h"

namespace sb::render {

namespace {
[[noreturn]] void Off(const char* what, const std::string& path) {
  throw std::runtime_error(std::string(what) + "(" + path + "): built without PCL (SOFTBENCH_WITH_PCL=OFF)");
}
}  // namespace

bool PclExportAvailable() { return false; }
void SaveCloudPcd(const std::string& path, const PointCloud&) { Off("SaveCloudPcd", path); }
void SaveDepthPng16(const std::string& path, const DepthImage&) { Off("SaveDepthPng16", path); }

}  // namespace sb::render
