// The only TU that includes PCL (compile cost: keep it that way).
#include <pcl/io/pcd_io.h>
#include <pcl/io/png_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <stdexcept>
#include <vector>

#include "softbench/render/export.h"

namespace sb::render {

bool PclExportAvailable() { return true; }

void SaveCloudPcd(const std::string& path, const PointCloud& cloud) {
  pcl::PointCloud<pcl::PointXYZ> pc;
  pc.resize(static_cast<std::size_t>(cloud.Size()));
  bool dense = true;
  for (int k = 0; k < cloud.Size(); ++k) {
    auto& p = pc[static_cast<std::size_t>(k)];
    p.x = static_cast<float>(cloud.p_W(0, k));
    p.y = static_cast<float>(cloud.p_W(1, k));
    p.z = static_cast<float>(cloud.p_W(2, k));
    dense = dense && std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
  }
  if (cloud.IsOrganised()) {
    pc.width = static_cast<std::uint32_t>(cloud.width);
    pc.height = static_cast<std::uint32_t>(cloud.height);
  } else {
    pc.width = static_cast<std::uint32_t>(cloud.Size());
    pc.height = 1;
  }
  pc.is_dense = dense;
  if (pc.empty()) throw std::runtime_error("SaveCloudPcd(" + path + "): empty cloud (PCL cannot write 0 points)");
  if (pcl::io::savePCDFileBinary(path, pc) != 0) throw std::runtime_error("SaveCloudPcd: cannot write " + path);
}

void SaveDepthPng16(const std::string& path, const DepthImage& depth) {
  if (depth.width <= 0 || depth.height <= 0) throw std::runtime_error("SaveDepthPng16(" + path + "): empty image");
  std::vector<unsigned short> mm(depth.z.size());
  for (std::size_t k = 0; k < mm.size(); ++k) {
    const double z = depth.z[k];
    mm[k] = z > 0 ? static_cast<unsigned short>(std::min(65535.0, std::round(1000.0 * z))) : 0;
  }
  // pcl::io::saveShortPNGFile wraps libpng (16-bit grey); it reports failure only through PCL's
  // console, so check the file afterwards.
  std::error_code ec;
  std::filesystem::remove(path, ec);
  pcl::io::saveShortPNGFile(path, mm.data(), depth.width, depth.height, 1);
  if (!std::filesystem::exists(path) || std::filesystem::file_size(path) == 0)
    throw std::runtime_error("SaveDepthPng16: cannot write " + path);
}

}  // namespace sb::render
