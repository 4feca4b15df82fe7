// SPDX-License-Identifier: Apache-2.0
// The one translation unit that compiles stb_image_write.
#include <stdexcept>

#include "tachy/sim/camera_renderer.hpp"

#define STB_IMAGE_WRITE_IMPLEMENTATION
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wold-style-cast"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wsign-compare"
#pragma GCC diagnostic ignored "-Wunused-parameter"
#pragma GCC diagnostic ignored "-Wshadow"
#include <stb_image_write.h>
#pragma GCC diagnostic pop

namespace tachy::sim {

void write_png(const hal::CameraImage& image, const std::string& path) {
  const auto expected = static_cast<std::size_t>(image.width_px) * static_cast<std::size_t>(image.height_px);
  if (image.width_px <= 0 || image.height_px <= 0 || image.pixels.size() != expected) {
    throw std::runtime_error("write_png '" + path + "': image size does not match its pixel buffer");
  }
  if (stbi_write_png(path.c_str(), image.width_px, image.height_px, 1, image.pixels.data(), image.width_px) == 0) {
    throw std::runtime_error("write_png '" + path + "': cannot write the file");
  }
}

}  // namespace tachy::sim
