#pragma once

// A small RGB canvas for the figures satstereo writes (error maps, confusion matrices, previews):
// pixels, filled rectangles and text in a built-in 3 x 5 pixel font (letters as capitals, digits,
// ". - % / : + ( )"), written as an 8-bit RGB PNG.

#include <array>
#include <string>

#include "satstereo/core/image.h"

namespace satstereo {

using Rgb8 = std::array<unsigned char, 3>;

class RgbCanvas {
 public:
  RgbCanvas(int width, int height, Rgb8 background);
  int width() const { return r_.width(); }
  int height() const { return r_.height(); }
  // Pixels outside the canvas are ignored.
  void Set(int x, int y, Rgb8 c);
  void FillRect(int x, int y, int w, int h, Rgb8 c);
  // Text with its top-left corner at (x, y), each font pixel a scale x scale square, 4 * scale per
  // character. Characters the font lacks are blank.
  void Text(int x, int y, const std::string& text, int scale, Rgb8 c);
  static int TextWidth(const std::string& text, int scale) { return static_cast<int>(text.size()) * 4 * scale; }
  const Image<unsigned char>& red() const { return r_; }
  const Image<unsigned char>& green() const { return g_; }
  const Image<unsigned char>& blue() const { return b_; }
  // Throws Error(kIo) naming the file; the file appears only when complete.
  void WritePng(const std::string& path) const;

 private:
  Image<unsigned char> r_, g_, b_;
};

}  // namespace satstereo
