#include "satstereo/core/pixel_fate.h"

namespace satstereo {

const char* PixelFateName(PixelFate fate) {
  static const char* const kNames[kPixelFates] = {"not matched",   "left-right",  "not unique", "range end",
                                                  "no range",      "speckle",     "median",     "matched",
                                                  "triangulation", "label check", "other tile", "point"};
  const int i = static_cast<int>(fate);
  return i < kPixelFates ? kNames[i] : nullptr;
}

}  // namespace satstereo
