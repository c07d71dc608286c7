#include "satstereo/core/label_codes.h"

namespace satstereo {

const char* LabelName(std::uint8_t code) {
  switch (code) {
    case kLabelNoData: return "no data";
    case kLabelGround: return "ground";
    case kLabelHighVegetation: return "high vegetation";
    case kLabelBuilding: return "building";
    case kLabelWater: return "water";
    case kLabelBridge: return "bridge";
    case kLabelUnlabeled: return "unlabeled";
    default: return nullptr;
  }
}

std::vector<std::string> LabelCategoryNames() {
  std::vector<std::string> names;
  for (int code = 0; code < 256; ++code) {
    const char* name = LabelName(static_cast<std::uint8_t>(code));
    if (name == nullptr) continue;
    names.resize(static_cast<std::size_t>(code) + 1);
    names[static_cast<std::size_t>(code)] = name;
  }
  return names;
}

std::uint8_t AsprsClassOfLabel(std::uint8_t code) {
  switch (code) {
    case kLabelGround:
    case kLabelHighVegetation:
    case kLabelBuilding:
    case kLabelWater:
    case kLabelBridge: return code;
    case kLabelUnlabeled:
    case kLabelNoData: return 1;
    default: return code >= 64 ? code : 1;
  }
}

}  // namespace satstereo
