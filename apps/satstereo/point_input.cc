#include "point_input.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>

#include "satstereo/core/error.h"

namespace satstereo::cli {

namespace {

bool ParseFinite(const std::string& text, double* value) {
  if (text.empty()) return false;
  errno = 0;
  char* end = nullptr;
  *value = std::strtod(text.c_str(), &end);
  return errno == 0 && end == text.c_str() + text.size() && std::isfinite(*value);
}

// Splits on blanks and commas.
std::vector<std::string> Fields(const std::string& line) {
  std::vector<std::string> fields;
  std::string current;
  for (char c : line) {
    if (c == ' ' || c == '\t' || c == ',' || c == '\r') {
      if (!current.empty()) fields.push_back(current);
      current.clear();
    } else {
      current.push_back(c);
    }
  }
  if (!current.empty()) fields.push_back(current);
  return fields;
}

std::array<double, 3> ParsePoint(const std::vector<std::string>& fields, const std::string& names,
                                 const std::string& where) {
  if (fields.size() != 3) {
    throw Error(ErrorCategory::kInvalidInput,
                where + ": expected three numbers " + names + ", got " + std::to_string(fields.size()) + " field(s)");
  }
  std::array<double, 3> point{};
  for (int i = 0; i < 3; ++i) {
    if (!ParseFinite(fields[i], &point[i])) {
      throw Error(ErrorCategory::kInvalidInput, where + ": '" + fields[i] + "' is not a finite number");
    }
  }
  return point;
}

}  // namespace

std::vector<std::array<double, 3>> ReadPoints(const std::vector<std::string>& args, const std::string& names,
                                              std::istream& in) {
  if (!(args.size() == 1 && args[0] == "-")) return {ParsePoint(args, names, "command line")};
  std::vector<std::array<double, 3>> points;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    const std::vector<std::string> fields = Fields(line);
    if (fields.empty() || fields[0][0] == '#') continue;
    points.push_back(ParsePoint(fields, names, "stdin line " + std::to_string(number)));
  }
  if (in.bad()) throw Error(ErrorCategory::kIo, "stdin: read error");
  return points;
}

}  // namespace satstereo::cli
