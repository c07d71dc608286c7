#pragma once

// The semantic label codes satstereo carries: US3D / DFC2019's, which are the ASPRS LAS classes for
// the five classes they share, plus US3D's 65 for unlabeled and 0 for no data.

#include <cstdint>
#include <string>
#include <vector>

namespace satstereo {

inline constexpr std::uint8_t kLabelNoData = 0;
inline constexpr std::uint8_t kLabelGround = 2;
inline constexpr std::uint8_t kLabelHighVegetation = 5;
inline constexpr std::uint8_t kLabelBuilding = 6;
inline constexpr std::uint8_t kLabelWater = 9;
inline constexpr std::uint8_t kLabelBridge = 17;  // elevated road or bridge
inline constexpr std::uint8_t kLabelUnlabeled = 65;

// "ground", "high vegetation", "building", "water", "bridge", "unlabeled", "no data"; nullptr for
// the other codes.
const char* LabelName(std::uint8_t code);
// The codes' names up to the highest named one (LabelName, "" where none): a label raster's
// category names.
std::vector<std::string> LabelCategoryNames();
// The ASPRS LAS 1.4 classification of a code: the shared classes keep their code, unlabeled and no
// data are 1 (unclassified), any other code is kept as a user-definable class when it is 64 or more
// and 1 otherwise.
std::uint8_t AsprsClassOfLabel(std::uint8_t code);

}  // namespace satstereo
