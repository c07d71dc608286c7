#pragma once

// For the Check(std::string* why) methods of option structs: names what is wrong and returns false.

#include <string>

namespace satstereo {

inline bool CheckFailed(std::string* why, const std::string& message) {
  if (why) *why = message;
  return false;
}

}  // namespace satstereo
