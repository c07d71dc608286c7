#pragma once

// The fuzz input parsed as JSON the way satstereo's readers parse a file (nlohmann::json, no
// comments); nullopt when it is not JSON (the readers' own error, tested elsewhere).

#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>

namespace satstereo::fuzz {

inline std::optional<nlohmann::json> ParseJson(const std::uint8_t* data, std::size_t size) {
  nlohmann::json j = nlohmann::json::parse(data, data + size, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) return std::nullopt;
  return j;
}

}  // namespace satstereo::fuzz
