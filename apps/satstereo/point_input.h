#pragma once

#include <array>
#include <istream>
#include <string>
#include <vector>

namespace satstereo::cli {

// The points of `rpc project` / `rpc localize`: either three numbers on the command line, or "-" and
// then one point per line of `in` (three numbers separated by blanks or commas; blank lines and lines
// starting with '#' are skipped). `names` is what the three numbers are ("LON LAT H"), for messages.
// Throws Error(kInvalidInput) naming the argument or the line that is not three finite numbers.
std::vector<std::array<double, 3>> ReadPoints(const std::vector<std::string>& args, const std::string& names,
                                              std::istream& in);

}  // namespace satstereo::cli
