#pragma once

// A size in a message: "512 bytes", "12.3 KiB", "45.6 MiB", "1.2 GiB" (never "0 MiB" for 10 KB).

#include <cstdint>
#include <cstdio>
#include <string>

namespace satstereo {

inline std::string ByteCount(std::uint64_t bytes) {
  if (bytes < 1024) return std::to_string(bytes) + " bytes";
  const char* units[] = {"KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
  double value = static_cast<double>(bytes) / 1024;
  int unit = 0;
  while (value >= 1024 && unit < 5) {
    value /= 1024;
    ++unit;
  }
  char text[32];
  std::snprintf(text, sizeof(text), value < 10 ? "%.1f %s" : "%.0f %s", value, units[unit]);
  return text;
}

}  // namespace satstereo
