// The bench's only PCL translation unit (a PCL include costs seconds of compile time): PCD
// reading and writing for recordings through pcl::PCLPointCloud2, which carries any field
// layout, so float64 clouds round-trip exactly and float32 files from other tools read too.
#include <pcl/PCLPointCloud2.h>
#include <pcl/io/pcd_io.h>

#include <cstring>
#include <filesystem>
#include <stdexcept>

#include <fmt/format.h>

#include "softbench/bench/pcd.h"

namespace sb::bench {

bool PcdAvailable() { return true; }

void WritePcd(const std::string& path, const PointCloud& cloud, PcdEncoding encoding) {
  if (cloud.Size() == 0) throw std::runtime_error(fmt::format("{}: cannot write a PCD file of 0 points", path));
  pcl::PCLPointCloud2 pc;
  const char* names[3] = {"x", "y", "z"};
  for (int k = 0; k < 3; ++k) {
    pcl::PCLPointField f;
    f.name = names[k];
    f.offset = static_cast<pcl::uindex_t>(k * sizeof(double));
    f.datatype = pcl::PCLPointField::FLOAT64;
    f.count = 1;
    pc.fields.push_back(f);
  }
  if (cloud.IsOrganised()) {
    pc.width = static_cast<pcl::uindex_t>(cloud.width);
    pc.height = static_cast<pcl::uindex_t>(cloud.height);
  } else {
    pc.width = static_cast<pcl::uindex_t>(cloud.Size());
    pc.height = 1;
  }
  pc.point_step = 3 * sizeof(double);
  pc.row_step = pc.point_step * pc.width;
  pc.is_bigendian = false;
  // Points is column-major 3×N: the columns are exactly the packed x y z records.
  pc.data.resize(static_cast<size_t>(cloud.Size()) * pc.point_step);
  std::memcpy(pc.data.data(), cloud.p_W.data(), pc.data.size());
  pc.is_dense = cloud.p_W.allFinite();
  pcl::PCDWriter w;
  const int rc = encoding == PcdEncoding::kBinary ? w.writeBinary(path, pc) : w.writeBinaryCompressed(path, pc);
  if (rc != 0) throw std::runtime_error(fmt::format("{}: cannot write the PCD file (PCL error {})", path, rc));
}

PointCloud ReadPcd(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw std::runtime_error(fmt::format("{}: no such file", path));
  pcl::PCLPointCloud2 pc;
  pcl::PCDReader r;
  if (r.read(path, pc) != 0) throw std::runtime_error(fmt::format("{}: cannot read it as a PCD file", path));
  const pcl::PCLPointField* xyz[3] = {nullptr, nullptr, nullptr};
  for (const auto& f : pc.fields)
    for (int k = 0; k < 3; ++k)
      if (f.name == std::string(1, "xyz"[k])) xyz[k] = &f;
  for (int k = 0; k < 3; ++k) {
    if (!xyz[k]) throw std::runtime_error(fmt::format("{}: no field '{}' (a cloud needs x, y and z)", path, "xyz"[k]));
    if (xyz[k]->datatype != pcl::PCLPointField::FLOAT32 && xyz[k]->datatype != pcl::PCLPointField::FLOAT64)
      throw std::runtime_error(fmt::format("{}: field '{}' is not float32 or float64 (PCD TYPE F, SIZE 4 or 8)", path,
                                           "xyz"[k]));
  }
  const size_t n = static_cast<size_t>(pc.width) * pc.height;
  if (pc.data.size() < n * pc.point_step)
    throw std::runtime_error(fmt::format("{}: {} bytes of data for {} points of {} bytes", path, pc.data.size(), n,
                                         pc.point_step));
  PointCloud cloud;
  cloud.p_W.resize(3, static_cast<Eigen::Index>(n));
  for (size_t i = 0; i < n; ++i) {
    const std::uint8_t* rec = pc.data.data() + i * pc.point_step;
    for (int k = 0; k < 3; ++k) {
      const std::uint8_t* p = rec + xyz[k]->offset;
      double v = 0;
      if (xyz[k]->datatype == pcl::PCLPointField::FLOAT64) {
        std::memcpy(&v, p, sizeof v);
      } else {
        float f = 0;
        std::memcpy(&f, p, sizeof f);
        v = f;
      }
      cloud.p_W(k, static_cast<Eigen::Index>(i)) = v;
    }
  }
  if (pc.height > 1) cloud.width = static_cast<int>(pc.width), cloud.height = static_cast<int>(pc.height);
  return cloud;
}

}  // namespace sb::bench
