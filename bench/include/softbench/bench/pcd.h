#pragma once
/// PCD files of world-frame point clouds, read and written with PCL's pcl::io (the format of
/// recordings, docs/recordings.md). Both throw std::runtime_error naming the path on failure.
#include <string>

#include "softbench/common/geometry.h"

namespace sb::bench {

/// False when built without PCL (CMake SOFTBENCH_WITH_PCL=OFF): then both functions below
/// throw std::runtime_error saying so.
bool PcdAvailable();

enum class PcdEncoding {
  kBinary,            ///< raw little-endian records (fastest to write and read)
  kBinaryCompressed,  ///< LZF-compressed columns (PCL's binary_compressed)
};

/// Writes the fields x y z as float64, so that a reader gets back the exact doubles the
/// controller saw. An organised cloud keeps width × height (and its NaN points); any other
/// cloud is written as width = points, height = 1. A cloud of 0 points cannot be written
/// (the PCD writer refuses it): the caller records "no points" instead.
void WritePcd(const std::string& path, const PointCloud& cloud, PcdEncoding encoding = PcdEncoding::kBinary);

/// Reads a PCD file of any encoding (ascii, binary, binary_compressed) whose x, y, z fields are
/// float32 or float64 (other fields, e.g. rgb or intensity, are ignored) [m]. width × height is
/// kept when height > 1 (an organised camera cloud); non-finite points are kept as they are
/// (the tracker skips them).
PointCloud ReadPcd(const std::string& path);

}  // namespace sb::bench
