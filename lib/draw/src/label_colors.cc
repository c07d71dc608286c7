#include "satstereo/draw/label_colors.h"

namespace satstereo {

std::array<unsigned char, 3> LabelColor(std::uint8_t code) {
  switch (code) {
    case 0: return {0, 0, 0};
    case 2: return {170, 120, 60};    // ground
    case 5: return {40, 150, 40};     // high vegetation
    case 6: return {210, 50, 40};     // building
    case 9: return {40, 90, 220};     // water
    case 17: return {240, 200, 40};   // bridge / elevated road
    case 65: return {150, 150, 150};  // unlabeled
    default: {
      // A hash that spreads neighbouring codes apart, kept away from black.
      const unsigned h = code * 2654435761u;
      return {static_cast<unsigned char>(64 + (h >> 24) % 192), static_cast<unsigned char>(64 + (h >> 16) % 192),
              static_cast<unsigned char>(64 + (h >> 8) % 192)};
    }
  }
}

std::vector<std::pair<int, std::array<unsigned char, 4>>> LabelColorTable() {
  std::vector<std::pair<int, std::array<unsigned char, 4>>> table;
  for (int code = 0; code < 256; ++code) {
    const auto c = LabelColor(static_cast<std::uint8_t>(code));
    table.push_back({code, {c[0], c[1], c[2], 255}});
  }
  return table;
}

std::vector<std::pair<int, std::array<unsigned char, 4>>> LabelColorTable(const std::array<bool, 256>& used) {
  std::vector<std::pair<int, std::array<unsigned char, 4>>> table;
  int last = -1;
  for (int code = 0; code < 256; ++code) last = used[static_cast<std::size_t>(code)] ? code : last;
  for (int code = 0; code <= last; ++code) {
    const auto c = LabelColor(static_cast<std::uint8_t>(code));
    table.push_back({code, used[static_cast<std::size_t>(code)] ? std::array<unsigned char, 4>{c[0], c[1], c[2], 255}
                                                                : std::array<unsigned char, 4>{0, 0, 0, 0}});
  }
  return table;
}

}  // namespace satstereo
