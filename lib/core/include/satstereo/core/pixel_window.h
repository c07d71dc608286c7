#pragma once

// A rectangle of whole pixels of an image: its first column and row, its size (width 0: empty).

namespace satstereo {

struct PixelWindow {
  int x = 0, y = 0, width = 0, height = 0;
  bool operator==(const PixelWindow&) const = default;
};

}  // namespace satstereo
