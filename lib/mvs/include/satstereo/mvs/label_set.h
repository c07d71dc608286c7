#pragma once

// A set of label codes (US3D / LAS, 0 - 255), for the per-point and per-cell membership tests of the
// rules that act on some labels only (the ground filter, the crowns, the label check, flat regions).

#include <array>
#include <cstdint>
#include <vector>

namespace satstereo {

class LabelSet {
 public:
  explicit LabelSet(const std::vector<std::uint8_t>& labels) {
    for (const std::uint8_t l : labels) member_[l] = true;
  }
  bool Contains(std::uint8_t label) const { return member_[label]; }

 private:
  std::array<bool, 256> member_{};
};

}  // namespace satstereo
