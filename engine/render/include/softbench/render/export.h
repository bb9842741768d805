#pragma once
/// File export. All functions throw std::runtime_error naming the path if writing fails.
#include <string>

#include "softbench/common/geometry.h"
#include "softbench/render/depth_image.h"
#include "softbench/render/figure_renderer.h"

namespace sb::render {

/// False when built without PCL (CMake SOFTBENCH_WITH_PCL=OFF): SaveCloudPcd and
/// SaveDepthPng16 then throw std::runtime_error saying so.
bool PclExportAvailable();

/// Binary PCD (pcl::io, pcl::PointXYZ as float32), openable by pcl_viewer and CloudCompare.
/// Organised clouds keep width × height and their NaN points (is_dense = false).
void SaveCloudPcd(const std::string& path, const PointCloud& cloud);

/// 16-bit single-channel PNG in millimetres (RealSense Z16 convention: 0 = invalid, value =
/// round(1000·z), saturated at 65535). Written with pcl::io::saveShortPNGFile (libpng).
void SaveDepthPng16(const std::string& path, const DepthImage& depth);

/// 8-bit RGB PNG (stb_image_write).
void SavePng(const std::string& path, const ColourImage& image);

}  // namespace sb::render
