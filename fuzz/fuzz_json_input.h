#pragma once

// The fuzz input parsed as JSON the way satstereo's readers parse a file (nlohmann::json, no
// comments), and the check the JSON formats' targets share: what the reader accepts, its writer
// writes, and the reader accepts again unchanged.

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <optional>

#include "satstereo/core/error.h"

namespace satstereo::fuzz {

// nullopt when the input is not JSON (the readers' own error, tested elsewhere).
inline std::optional<nlohmann::json> ParseJson(const std::uint8_t* data, std::size_t size) {
  nlohmann::json j = nlohmann::json::parse(data, data + size, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) return std::nullopt;
  return j;
}

// `read(json, source)` may refuse the input with satstereo::Error only; `accept(value)` says whether
// a value read is one the writer must round-trip (e.g. one that passes its Check()); `write(value)`
// gives JSON that `read` must accept and that must write back to itself.
template <typename Read, typename Accept, typename Write>
int ReadWriteReadBack(const std::uint8_t* data, std::size_t size, Read read, Accept accept, Write write) {
  const std::optional<nlohmann::json> j = ParseJson(data, size);
  if (!j) return 0;
  decltype(read(*j, "")) value;
  try {
    value = read(*j, "fuzz input");
  } catch (const Error&) {
    return 0;
  }
  if (!accept(value)) return 0;
  try {
    const nlohmann::json written = write(value);
    if (write(read(written, "written")) != written) std::abort();
  } catch (const Error&) {
    std::abort();  // its own output refused
  }
  return 0;
}

}  // namespace satstereo::fuzz
