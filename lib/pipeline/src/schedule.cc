#include "satstereo/pipeline/schedule.h"

#include <algorithm>
#include <cctype>
#include <string_view>

#include "satstereo/core/error.h"

namespace satstereo {

namespace {

// A non-negative decimal number, or -1.
long long ParseCount(std::string_view text) {
  if (text.empty() || text.size() > 12) return -1;
  long long v = 0;
  for (const char c : text) {
    if (!std::isdigit(static_cast<unsigned char>(c))) return -1;
    v = v * 10 + (c - '0');
  }
  return v;
}

}  // namespace

std::vector<int> ParseIdList(const std::string& list, int total, const std::string& what) {
  std::vector<int> ids;
  if (list.empty()) {
    for (int i = 0; i < total; ++i) ids.push_back(i);
    return ids;
  }
  std::vector<bool> taken(static_cast<std::size_t>(std::max(0, total)), false);
  std::string_view rest(list);
  while (!rest.empty()) {
    const std::size_t comma = rest.find(',');
    const std::string_view item = rest.substr(0, comma);
    rest = comma == std::string_view::npos ? std::string_view() : rest.substr(comma + 1);
    const std::size_t dash = item.find('-');
    long long first = 0, last = 0;
    if (dash == std::string_view::npos) {
      first = last = ParseCount(item);
    } else {
      first = ParseCount(item.substr(0, dash));
      const std::string_view tail = item.substr(dash + 1);
      last = tail.empty() ? total - 1LL : ParseCount(tail);  // "12-": to the end
    }
    if (first < 0 || last < 0 || first > last) {
      throw Error(ErrorCategory::kInvalidInput,
                  "'" + list + "': '" + std::string(item) + "' is not a " + what + " or a range FIRST-LAST");
    }
    if (last >= total) {
      throw Error(ErrorCategory::kInvalidInput, "'" + list + "': " + what + " " + std::to_string(last) +
                                                    " is not in the plan (" + std::to_string(total) + ": 0 - " +
                                                    std::to_string(total - 1) + ")");
    }
    for (long long i = first; i <= last; ++i) {
      if (!taken[static_cast<std::size_t>(i)]) ids.push_back(static_cast<int>(i));
      taken[static_cast<std::size_t>(i)] = true;
    }
  }
  return ids;
}

std::vector<int> ShareOf(int index, int count, int total) {
  if (count < 1 || index < 0 || index >= count) {
    throw Error(ErrorCategory::kInvalidInput,
                "share " + std::to_string(index) + " of " + std::to_string(count) + ": need 0 <= index < count");
  }
  std::vector<int> ids;
  for (int i = index; i < total; i += count) ids.push_back(i);
  return ids;
}

}  // namespace satstereo
