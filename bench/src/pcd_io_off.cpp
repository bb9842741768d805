// pcd.h without PCL (CMake SOFTBENCH_WITH_PCL=OFF): recordings cannot be written or read.
#include <stdexcept>

#include "softbench/bench/pcd.h"

namespace sb::bench {

namespace {
[[noreturn]] void Off(const std::string& path) {
  throw std::runtime_error(path + ": this softbench was built without PCL (SOFTBENCH_WITH_PCL=OFF), so it reads and "
                                  "writes no PCD files; install libpcl-dev and reconfigure with -DSOFTBENCH_WITH_PCL=ON");
}
}  // namespace

bool PcdAvailable() { return false; }
void WritePcd(const std::string& path, const PointCloud&, PcdEncoding) { Off(path); }
PointCloud ReadPcd(const std::string& path) { Off(path); }

}  // namespace sb::bench
