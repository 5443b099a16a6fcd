#pragma once
/// \file
/// Pictures on the host: an RGB image with a few drawing calls and a PNG writer that needs no
/// image library (stored deflate blocks: larger files, no dependency).

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

namespace irl::host {

struct Rgb {
  std::uint8_t r = 0, g = 0, b = 0;
};

/// Pixels row by row from the top, three bytes each.
struct RgbImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> pixels;

  RgbImage(int w, int h, Rgb background) : width(w), height(h), pixels(3 * static_cast<std::size_t>(w) * static_cast<std::size_t>(h)) {
    Fill(0, 0, w, h, background);
  }
  void Set(int x, int y, Rgb c) {
    if (x < 0 || y < 0 || x >= width || y >= height) return;
    const std::size_t k = 3 * (static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x));
    pixels[k] = c.r;
    pixels[k + 1] = c.g;
    pixels[k + 2] = c.b;
  }
  /// The rectangle [x0, x1) x [y0, y1), clipped.
  void Fill(int x0, int y0, int x1, int y1, Rgb c);
  /// A straight line `thickness` pixels wide.
  void Line(int x0, int y0, int x1, int y1, int thickness, Rgb c);
};

/// Writes `image` as an 8-bit RGB PNG; false if the image is empty or the file cannot be written.
[[nodiscard]] bool WritePng(const std::string& path, const RgbImage& image);

}  // namespace irl::host
