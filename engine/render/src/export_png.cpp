#include <stb_image_write.h>

#include <stdexcept>

#include "softbench/render/export.h"

namespace sb::render {

void SavePng(const std::string& path, const ColourImage& image) {
  if (image.width <= 0 || image.height <= 0 ||
      image.rgb.size() != static_cast<std::size_t>(image.width) * image.height * 3)
    throw std::runtime_error("SavePng(" + path + "): empty or inconsistent image");
  if (!stbi_write_png(path.c_str(), image.width, image.height, 3, image.rgb.data(), image.width * 3))
    throw std::runtime_error("SavePng: cannot write " + path);
}

}  // namespace sb::render
