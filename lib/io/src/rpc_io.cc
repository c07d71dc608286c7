#include "satstereo/io/rpc_io.h"

#include <cpl_minixml.h>

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <vector>

#include "satstereo/core/atomic_output.h"
#include "satstereo/core/error.h"
#include "satstereo/io/raster_dataset.h"

namespace satstereo {

namespace {

const char* const kCoefficientKeys[] = {"LINE_NUM_COEFF", "LINE_DEN_COEFF", "SAMP_NUM_COEFF", "SAMP_DEN_COEFF"};

std::string Trim(const std::string& s) {
  std::size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  return s.substr(b, e - b);
}

std::string Upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

// A number at the start of `text`; units or a ';' may follow ("+005124.00 pixels").
double ParseLeadingNumber(const std::string& text, const std::string& key, const std::string& source) {
  const std::string t = Trim(text);
  char* end = nullptr;
  const double value = std::strtod(t.c_str(), &end);
  if (end == t.c_str() || !std::isfinite(value) ||
      (*end != '\0' && !std::isspace(static_cast<unsigned char>(*end)) && *end != ';' && *end != ',')) {
    throw Error(ErrorCategory::kInvalidInput,
                source + ": RPC " + key + " value '" + t.substr(0, 40) + "' is not a number");
  }
  return value;
}

std::vector<double> ParseNumberList(const std::string& text, const std::string& key, const std::string& source) {
  std::vector<double> out;
  std::string token;
  std::istringstream in(text);
  while (in >> token) {
    while (!token.empty() && (token.back() == ',' || token.back() == ';' || token.back() == ')')) token.pop_back();
    while (!token.empty() && token.front() == '(') token.erase(0, 1);
    if (token.empty()) continue;
    out.push_back(ParseLeadingNumber(token, key, source));
  }
  return out;
}

// Canonical items: GDAL's RPC metadata keys, coefficient lists as 20 numbers.
using Items = std::map<std::string, std::string>;

const std::string& Require(const Items& items, const std::string& key, const std::string& source) {
  const auto it = items.find(key);
  if (it == items.end() || Trim(it->second).empty()) {
    throw Error(ErrorCategory::kMissingRpc, source + ": RPC key " + key + " is missing");
  }
  return it->second;
}

std::array<double, 20> Coefficients(const Items& items, const std::string& key, const std::string& source) {
  const std::vector<double> values = ParseNumberList(Require(items, key, source), key, source);
  if (values.size() != 20) {
    throw Error(ErrorCategory::kInvalidInput,
                source + ": RPC " + key + " has " + std::to_string(values.size()) + " coefficients (must be 20)");
  }
  std::array<double, 20> out{};
  std::copy(values.begin(), values.end(), out.begin());
  return out;
}

// The shortest text that reads back to exactly `v` (794.25, not 794.25000000000011).
std::string ExactNumber(double v) {
  char buffer[40];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), v);
  return std::string(buffer, result.ptr);
}

std::string JoinNumbers(const std::vector<double>& values) {
  std::string out;
  for (double v : values) {
    if (!out.empty()) out += ' ';
    out += ExactNumber(v);
  }
  return out;
}

std::string ReadText(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::exists(path, ec) && !std::filesystem::is_regular_file(path, ec)) {
    throw Error(ErrorCategory::kIo, path + ": not a regular file (a pipe, a device or a folder), not an RPC file");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(ErrorCategory::kIo, path + ": cannot read the RPC file (missing or unreadable)");
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// "KEY: value units" lines; LINE_NUM_COEFF_1..20 are gathered into LINE_NUM_COEFF. A key given twice
// is refused (Error(kMissingRpc) naming `source`): which copy holds the RPC cannot be told.
Items ParseKeyValueText(const std::string& text, char separator, bool zero_based_coefficients,
                        const std::string& source) {
  Items items;
  std::map<std::string, std::array<std::string, 20>> coefficient_parts;
  std::map<std::string, int> seen;  // key -> line
  std::istringstream in(text);
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    const auto sep = line.find(separator);
    if (sep == std::string::npos) continue;
    const std::string key = Upper(Trim(line.substr(0, sep)));
    const auto ends_with = [&](const char* tail) {
      const std::string t = tail;
      return key.size() > t.size() && key.compare(key.size() - t.size(), t.size(), t) == 0;
    };
    const bool rpc_key = ends_with("_OFF") || ends_with("_SCALE") || key.find("_COEFF") != std::string::npos;
    if (rpc_key) {  // other keys (an OSSIM .geom's "type:") may repeat
      const auto [at, first] = seen.emplace(key, number);
      if (!first) {
        throw Error(ErrorCategory::kMissingRpc, source + ": " + key + " is given twice (lines " +
                                                    std::to_string(at->second) + " and " + std::to_string(number) +
                                                    "): which one holds the RPC cannot be told");
      }
    }
    const std::string value = Trim(line.substr(sep + 1));
    bool is_coefficient = false;
    for (const char* base : kCoefficientKeys) {
      const std::string prefix = std::string(base) + "_";
      if (key.rfind(prefix, 0) == 0 && key.size() > prefix.size()) {
        const std::string index_text = key.substr(prefix.size());
        if (index_text.find_first_not_of("0123456789") != std::string::npos) continue;
        int number_in_key = -1;
        std::from_chars(index_text.data(), index_text.data() + index_text.size(), number_in_key);
        const int index = number_in_key - (zero_based_coefficients ? 0 : 1);
        if (number_in_key < 0 || index < 0 || index >= 20) {
          throw Error(ErrorCategory::kInvalidInput, source + ": " + key + " (line " + std::to_string(number) +
                                                        "): the coefficients are numbered " +
                                                        (zero_based_coefficients ? "0 to 19" : "1 to 20"));
        }
        coefficient_parts[base][index] = value;
        is_coefficient = true;
      }
    }
    if (!is_coefficient) items[key == "LON_OFF" ? "LONG_OFF" : key == "LON_SCALE" ? "LONG_SCALE" : key] = value;
  }
  for (const auto& [base, parts] : coefficient_parts) {
    std::string joined;
    bool complete = true;
    for (const auto& p : parts) {
      complete = complete && !p.empty();
      joined += Trim(p.substr(0, p.find_first_of(" \t"))) + " ";
    }
    if (complete) items[base] = joined;
  }
  return items;
}

// DigitalGlobe .RPB: `lineOffset = 11984;` and `lineNumCoef = ( a, b, ... );` over several lines.
Items ParseRpb(const std::string& text) {
  static const std::pair<const char*, const char*> kNames[] = {
      {"ERRBIAS", "ERR_BIAS"},           {"ERRRAND", "ERR_RAND"},           {"LINEOFFSET", "LINE_OFF"},
      {"SAMPOFFSET", "SAMP_OFF"},        {"LATOFFSET", "LAT_OFF"},          {"LONGOFFSET", "LONG_OFF"},
      {"HEIGHTOFFSET", "HEIGHT_OFF"},    {"LINESCALE", "LINE_SCALE"},       {"SAMPSCALE", "SAMP_SCALE"},
      {"LATSCALE", "LAT_SCALE"},         {"LONGSCALE", "LONG_SCALE"},       {"HEIGHTSCALE", "HEIGHT_SCALE"},
      {"LINENUMCOEF", "LINE_NUM_COEFF"}, {"LINEDENCOEF", "LINE_DEN_COEFF"}, {"SAMPNUMCOEF", "SAMP_NUM_COEFF"},
      {"SAMPDENCOEF", "SAMP_DEN_COEFF"}};
  Items items;
  std::size_t pos = 0;
  while (true) {
    const auto eq = text.find('=', pos);
    if (eq == std::string::npos) break;
    const auto line_start = text.rfind('\n', eq);
    const std::size_t key_start = line_start == std::string::npos ? 0 : line_start + 1;
    const std::string key = Upper(Trim(text.substr(key_start, eq - key_start)));
    // A value ends at ';' (lists in parentheses span lines); "BEGIN_GROUP = IMAGE" lines have no ';'.
    std::size_t value_start = eq + 1;
    while (value_start < text.size() && (text[value_start] == ' ' || text[value_start] == '\t')) ++value_start;
    std::size_t end;
    if (value_start < text.size() && text[value_start] == '(') {
      end = text.find(')', value_start);
    } else {
      end = std::min(text.find(';', value_start), text.find('\n', value_start));
    }
    if (end == std::string::npos) end = text.size();
    const std::string value = Trim(text.substr(value_start, end - value_start + (text[value_start] == '(' ? 1 : 0)));
    for (const auto& [rpb, gdal] : kNames) {
      if (key == rpb) items[gdal] = value;
    }
    pos = end;
  }
  return items;
}

struct XmlTree {
  explicit XmlTree(CPLXMLNode* n) : root(n) {}
  ~XmlTree() {
    if (root != nullptr) CPLDestroyXMLNode(root);
  }
  CPLXMLNode* root;
};

// Airbus DIMAP v2 RPC (Pléiades, SPOT 6/7): offsets are 1-based (first pixel centre at 1).
Items ParseDimap(CPLXMLNode* rfm, RationalPolynomial* inverse_lon, RationalPolynomial* inverse_lat, bool* has_inverse,
                 const std::string& source) {
  Items items;
  CPLXMLNode* validity = CPLGetXMLNode(rfm, "RFM_Validity");
  if (validity == nullptr) throw Error(ErrorCategory::kMissingRpc, source + ": DIMAP RFM_Validity is missing");
  for (const RpcNormalizationTerm& term : kRpcNormalization) {
    const char* value = CPLGetXMLValue(validity, term.name, nullptr);
    if (value != nullptr) items[term.name] = value;
  }
  for (const char* key : {"LINE_OFF", "SAMP_OFF"}) {
    if (items.count(key)) {
      items[key] = ExactNumber(ParseLeadingNumber(items[key], key, source) - 1.0);
    }
  }
  CPLXMLNode* inverse = CPLGetXMLNode(rfm, "Inverse_Model");  // ground -> image
  if (inverse == nullptr) throw Error(ErrorCategory::kMissingRpc, source + ": DIMAP Inverse_Model is missing");
  auto gather = [&](CPLXMLNode* model, const std::string& base) {
    std::vector<double> values;
    for (int i = 1; i <= 20; ++i) {
      const std::string key = base + "_" + std::to_string(i);
      const char* value = CPLGetXMLValue(model, key.c_str(), nullptr);
      if (value == nullptr) throw Error(ErrorCategory::kMissingRpc, source + ": DIMAP " + key + " is missing");
      values.push_back(ParseLeadingNumber(value, key, source));
    }
    return values;
  };
  for (const char* key : kCoefficientKeys) items[key] = JoinNumbers(gather(inverse, key));
  // Direct_Model (image -> ground): SAMP_* give the longitude, LINE_* the latitude (rpcm's reading).
  *has_inverse = false;
  if (CPLXMLNode* direct = CPLGetXMLNode(rfm, "Direct_Model")) {
    auto to_array = [](const std::vector<double>& v) {
      std::array<double, 20> a{};
      std::copy(v.begin(), v.end(), a.begin());
      return a;
    };
    inverse_lon->num = to_array(gather(direct, "SAMP_NUM_COEFF"));
    inverse_lon->den = to_array(gather(direct, "SAMP_DEN_COEFF"));
    inverse_lat->num = to_array(gather(direct, "LINE_NUM_COEFF"));
    inverse_lat->den = to_array(gather(direct, "LINE_DEN_COEFF"));
    *has_inverse = true;
  }
  return items;
}

// DigitalGlobe product XML: <isd><RPB><IMAGE><LINEOFFSET>... <LINENUMCOEFList><LINENUMCOEF>20 numbers.
Items ParseDigitalGlobeXml(CPLXMLNode* image) {
  static const std::pair<const char*, const char*> kNames[] = {{"ERRBIAS", "ERR_BIAS"},
                                                               {"ERRRAND", "ERR_RAND"},
                                                               {"LINEOFFSET", "LINE_OFF"},
                                                               {"SAMPOFFSET", "SAMP_OFF"},
                                                               {"LATOFFSET", "LAT_OFF"},
                                                               {"LONGOFFSET", "LONG_OFF"},
                                                               {"HEIGHTOFFSET", "HEIGHT_OFF"},
                                                               {"LINESCALE", "LINE_SCALE"},
                                                               {"SAMPSCALE", "SAMP_SCALE"},
                                                               {"LATSCALE", "LAT_SCALE"},
                                                               {"LONGSCALE", "LONG_SCALE"},
                                                               {"HEIGHTSCALE", "HEIGHT_SCALE"},
                                                               {"LINENUMCOEFList.LINENUMCOEF", "LINE_NUM_COEFF"},
                                                               {"LINEDENCOEFList.LINEDENCOEF", "LINE_DEN_COEFF"},
                                                               {"SAMPNUMCOEFList.SAMPNUMCOEF", "SAMP_NUM_COEFF"},
                                                               {"SAMPDENCOEFList.SAMPDENCOEF", "SAMP_DEN_COEFF"}};
  Items items;
  for (const auto& [xml, gdal] : kNames) {
    const char* value = CPLGetXMLValue(image, xml, nullptr);
    if (value != nullptr) items[gdal] = value;
  }
  return items;
}

Items ParseRpcmJson(const std::string& text, const std::string& source, RpcModel* extra) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw Error(ErrorCategory::kInvalidInput, source + ": not valid JSON: " + e.what());
  }
  const nlohmann::json& rpc = j.contains("rpc") ? j["rpc"] : j;
  if (!rpc.is_object()) throw Error(ErrorCategory::kMissingRpc, source + ": JSON has no 'rpc' object");
  static const std::pair<const char*, const char*> kNames[] = {
      {"row_offset", "LINE_OFF"},    {"col_offset", "SAMP_OFF"},    {"lat_offset", "LAT_OFF"},
      {"lon_offset", "LONG_OFF"},    {"alt_offset", "HEIGHT_OFF"},  {"row_scale", "LINE_SCALE"},
      {"col_scale", "SAMP_SCALE"},   {"lat_scale", "LAT_SCALE"},    {"lon_scale", "LONG_SCALE"},
      {"alt_scale", "HEIGHT_SCALE"}, {"row_num", "LINE_NUM_COEFF"}, {"row_den", "LINE_DEN_COEFF"},
      {"col_num", "SAMP_NUM_COEFF"}, {"col_den", "SAMP_DEN_COEFF"}};
  Items items;
  for (const auto& [name, gdal] : kNames) {
    if (!rpc.contains(name)) continue;
    const auto& v = rpc[name];
    if (v.is_number()) {
      items[gdal] = ExactNumber(v.get<double>());
    } else if (v.is_array()) {
      std::vector<double> values;
      for (const auto& x : v) {
        if (!x.is_number()) throw Error(ErrorCategory::kInvalidInput, source + ": '" + name + "' has a non-number");
        values.push_back(x.get<double>());
      }
      items[gdal] = JoinNumbers(values);
    } else {
      throw Error(ErrorCategory::kInvalidInput, source + ": '" + std::string(name) + "' is not a number");
    }
  }
  auto array20 = [&](const char* name) {
    std::array<double, 20> a{};
    const auto& v = rpc[name];
    if (!v.is_array() || v.size() != 20) {
      throw Error(ErrorCategory::kInvalidInput, source + ": '" + std::string(name) + "' must hold 20 numbers");
    }
    for (int i = 0; i < 20; ++i) a[i] = v[i].get<double>();
    return a;
  };
  if (rpc.contains("lon_num") && rpc.contains("lon_den") && rpc.contains("lat_num") && rpc.contains("lat_den")) {
    extra->inverse_lon = RationalPolynomial{array20("lon_num"), array20("lon_den")};
    extra->inverse_lat = RationalPolynomial{array20("lat_num"), array20("lat_den")};
  }
  return items;
}

}  // namespace

RpcModel RpcFromGdalMetadata(const Items& items, const std::string& source) {
  RpcModel rpc;
  rpc.source = source;
  auto number = [&](const char* key) { return ParseLeadingNumber(Require(items, key, source), key, source); };
  for (const RpcNormalizationTerm& term : kRpcNormalization) rpc.*term.member = number(term.name);
  rpc.line.num = Coefficients(items, "LINE_NUM_COEFF", source);
  rpc.line.den = Coefficients(items, "LINE_DEN_COEFF", source);
  rpc.samp.num = Coefficients(items, "SAMP_NUM_COEFF", source);
  rpc.samp.den = Coefficients(items, "SAMP_DEN_COEFF", source);
  if (items.count("ERR_BIAS")) rpc.err_bias_m = ParseLeadingNumber(items.at("ERR_BIAS"), "ERR_BIAS", source);
  if (items.count("ERR_RAND")) rpc.err_rand_m = ParseLeadingNumber(items.at("ERR_RAND"), "ERR_RAND", source);
  for (const RpcNormalizationTerm& term : kRpcNormalization) {
    if (term.is_scale && rpc.*term.member == 0.0) {
      throw Error(ErrorCategory::kInvalidInput, source + ": RPC " + term.name + " is 0 (must be non-zero)");
    }
  }
  return rpc;
}

std::map<std::string, std::string> RpcToGdalMetadata(const RpcModel& rpc) {
  std::map<std::string, std::string> items;
  auto put = [&items](const char* key, double v) { items[key] = JoinNumbers({v}); };
  for (const RpcNormalizationTerm& term : kRpcNormalization) put(term.name, rpc.*term.member);
  put("ERR_BIAS", rpc.err_bias_m);
  put("ERR_RAND", rpc.err_rand_m);
  auto list = [](const std::array<double, 20>& a) { return JoinNumbers(std::vector<double>(a.begin(), a.end())); };
  items["LINE_NUM_COEFF"] = list(rpc.line.num);
  items["LINE_DEN_COEFF"] = list(rpc.line.den);
  items["SAMP_NUM_COEFF"] = list(rpc.samp.num);
  items["SAMP_DEN_COEFF"] = list(rpc.samp.den);
  return items;
}

RpcModel RoundedForRpc00b(const RpcModel& rpc) {
  RpcModel out = rpc;
  // Through the text GDAL writes, so that the doubles equal what it reads back.
  auto decimals = [](double v, int digits) {
    char text[48];
    std::snprintf(text, sizeof(text), "%.*f", digits, v);
    return std::strtod(text, nullptr);
  };
  out.line_off = std::round(rpc.line_off);
  out.samp_off = std::round(rpc.samp_off);
  out.height_off = std::round(rpc.height_off);
  out.line_scale = std::round(rpc.line_scale);
  out.samp_scale = std::round(rpc.samp_scale);
  out.height_scale = std::round(rpc.height_scale);
  out.lat_off = decimals(rpc.lat_off, 4);
  out.lon_off = decimals(rpc.lon_off, 4);
  out.lat_scale = decimals(rpc.lat_scale, 4);
  out.lon_scale = decimals(rpc.lon_scale, 4);
  out.err_bias_m = rpc.err_bias_m < 0 ? 0.0 : decimals(rpc.err_bias_m, 2);
  out.err_rand_m = rpc.err_rand_m < 0 ? 0.0 : decimals(rpc.err_rand_m, 2);
  auto coefficient = [](double v) {
    char text[32];
    std::snprintf(text, sizeof(text), "%+.6E", v);
    const double rounded = std::strtod(text, nullptr);
    // One exponent digit: GDAL writes anything below 1E-9 as 0.
    return std::abs(rounded) < 1e-9 ? 0.0 : rounded;
  };
  for (RationalPolynomial* p : {&out.line, &out.samp}) {
    for (double& c : p->num) c = coefficient(c);
    for (double& c : p->den) c = coefficient(c);
  }
  out.source = rpc.source + " (RPC00B precision)";
  return out;
}

namespace {

// GDAL's NITF driver reads each field of the RPC00B (or RPC00A) TRE with atof: a field that is not a
// number becomes 0 and the model is silently another. The raw TRE is checked field by field first
// (STDI-0002 Appendix E: 13 fields of fixed width, then 80 coefficients of 12 characters).
void CheckRpc00bFields(const std::string& tre, const std::string& tag, const std::string& source) {
  static const struct {
    const char* name;
    int width;
  } kFields[] = {{"SUCCESS", 1},   {"ERR_BIAS", 7},   {"ERR_RAND", 7},    {"LINE_OFF", 6},   {"SAMP_OFF", 5},
                 {"LAT_OFF", 8},   {"LONG_OFF", 9},   {"HEIGHT_OFF", 5},  {"LINE_SCALE", 6}, {"SAMP_SCALE", 5},
                 {"LAT_SCALE", 8}, {"LONG_SCALE", 9}, {"HEIGHT_SCALE", 5}};
  static const char* const kCoefficients[] = {"LINE_NUM_COEFF", "LINE_DEN_COEFF", "SAMP_NUM_COEFF", "SAMP_DEN_COEFF"};
  constexpr std::size_t kLength = 81 + 80 * 12;
  if (tre.size() < kLength) {
    throw Error(ErrorCategory::kInvalidInput, source + ": the " + tag + " TRE is truncated (" +
                                                  std::to_string(tre.size()) + " of " + std::to_string(kLength) +
                                                  " characters)");
  }
  const auto check = [&](std::size_t at, int width, const std::string& name) {
    const std::string field = tre.substr(at, static_cast<std::size_t>(width));
    const std::string value = Trim(field);
    char* end = nullptr;
    const double v = value.empty() ? 0.0 : std::strtod(value.c_str(), &end);
    if (value.empty() || end != value.c_str() + value.size() || !std::isfinite(v)) {
      throw Error(ErrorCategory::kInvalidInput,
                  source + ": the " + tag + " TRE's " + name + " is not a number: \"" + field + "\"");
    }
  };
  std::size_t at = 0;
  for (const auto& f : kFields) {
    check(at, f.width, f.name);
    at += static_cast<std::size_t>(f.width);
  }
  for (int k = 0; k < 80; ++k, at += 12) {
    check(at, 12, std::string(kCoefficients[k / 20]) + "_" + std::to_string(k % 20 + 1));
  }
}

}  // namespace

RpcModel ReadImageRpc(const std::string& image_path) {
  const RasterDataset raster(image_path);
  const auto items = raster.Metadata("RPC");
  if (items.empty()) {
    throw Error(ErrorCategory::kMissingRpc, image_path + ": the image has no RPC (give one with --rpc FILE)");
  }
  if (raster.driver_name() == "NITF") {
    const auto tres = raster.Metadata("TRE");
    for (const char* tag : {"RPC00B", "RPC00A"}) {
      if (const auto it = tres.find(tag); it != tres.end()) CheckRpc00bFields(it->second, tag, image_path);
    }
  }
  return RpcFromGdalMetadata(items, image_path);
}

namespace {

// True when the file starts as a NITF (its header is text) or holds a NUL byte in its first 4 KiB, as
// every binary raster's header does (TIFF, BigTIFF, JPEG 2000, PNG, JPEG) and no RPC text format.
bool LooksLikeRaster(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string head(4096, '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<std::size_t>(in.gcount()));
  return head.starts_with("NITF") || head.starts_with("NSIF") || head.find('\0') != std::string::npos;
}

}  // namespace

RpcModel ReadRpcFile(const std::string& path) {
  // An image's RPC domain is one of the formats read (--rpc other.ntf, IMAGE:other.tif).
  std::error_code ec;
  if (std::filesystem::is_regular_file(path, ec) && LooksLikeRaster(path)) return ReadImageRpc(path);
  return ParseRpcText(ReadText(path), path);
}

RpcModel ParseRpcText(const std::string& text, const std::string& source) {
  const std::string trimmed = Trim(text.substr(0, 4096));
  if (trimmed.empty()) throw Error(ErrorCategory::kInvalidInput, source + ": the RPC file is empty");

  if (trimmed[0] == '{') {
    RpcModel extra;
    RpcModel rpc = RpcFromGdalMetadata(ParseRpcmJson(text, source, &extra), source);
    rpc.inverse_lon = extra.inverse_lon;
    rpc.inverse_lat = extra.inverse_lat;
    return rpc;
  }
  if (trimmed[0] == '<') {
    XmlTree tree(CPLParseXMLString(text.c_str()));
    if (tree.root == nullptr) {
      throw Error(ErrorCategory::kInvalidInput, source + ": malformed XML (truncated?)");
    }
    if (CPLXMLNode* rfm = CPLSearchXMLNode(tree.root, "=Global_RFM")) {
      RationalPolynomial lon, lat;
      bool has_inverse = false;
      RpcModel rpc = RpcFromGdalMetadata(ParseDimap(rfm, &lon, &lat, &has_inverse, source), source);
      if (has_inverse) {
        rpc.inverse_lon = lon;
        rpc.inverse_lat = lat;
      }
      return rpc;
    }
    if (CPLXMLNode* rpb = CPLSearchXMLNode(tree.root, "=RPB")) {
      CPLXMLNode* image = CPLGetXMLNode(rpb, "IMAGE");
      if (image == nullptr) throw Error(ErrorCategory::kMissingRpc, source + ": <RPB> has no <IMAGE> block");
      return RpcFromGdalMetadata(ParseDigitalGlobeXml(image), source);
    }
    const CPLXMLNode* first = tree.root;
    while (first != nullptr && first->eType != CXT_Element) first = first->psNext;
    throw Error(ErrorCategory::kInvalidInput, source + ": unsupported RPC XML (root element <" +
                                                  std::string(first ? first->pszValue : "?") +
                                                  ">); expected Airbus DIMAP (Global_RFM) or DigitalGlobe (<RPB>)");
  }
  // Text formats.
  if (text.find("ossimPleiadesModel") != std::string::npos || text.find("polynomial_format:") != std::string::npos) {
    const Items items = ParseKeyValueText(text, ':', /*zero_based_coefficients=*/true, source);
    const auto format = items.find("POLYNOMIAL_FORMAT");
    if (format != items.end() && Trim(format->second) != "B") {
      throw Error(ErrorCategory::kInvalidInput,
                  source + ": OSSIM polynomial_format " + format->second + " is not supported (only B = RPC00B)");
    }
    return RpcFromGdalMetadata(items, source);
  }
  if (Upper(text).find("LINEOFFSET") != std::string::npos && text.find('=') != std::string::npos) {
    return RpcFromGdalMetadata(ParseRpb(text), source);
  }
  return RpcFromGdalMetadata(ParseKeyValueText(text, ':', /*zero_based_coefficients=*/false, source), source);
}

RpcModel ReadRpc(const std::string& image_path, const std::string& rpc_file) {
  return rpc_file.empty() ? ReadImageRpc(image_path) : ReadRpcFile(rpc_file);
}

void WriteRpcText(const std::string& path, const RpcModel& rpc) {
  AtomicOutput output(path);
  {
    std::ofstream out(output.temp_path());
    const auto items = RpcToGdalMetadata(rpc);
    const char* const order[] = {"ERR_BIAS",   "ERR_RAND",   "LINE_OFF",   "SAMP_OFF",  "LAT_OFF",    "LONG_OFF",
                                 "HEIGHT_OFF", "LINE_SCALE", "SAMP_SCALE", "LAT_SCALE", "LONG_SCALE", "HEIGHT_SCALE"};
    for (const char* key : order) out << key << ": " << items.at(key) << "\n";
    for (const char* key : kCoefficientKeys) {
      std::istringstream values(items.at(key));
      std::string v;
      for (int i = 1; values >> v; ++i) out << key << "_" << i << ": " << v << "\n";
    }
    out.flush();
    if (!out) throw Error(ErrorCategory::kIo, path + ": cannot write the RPC file (disk full?)");
  }
  output.Commit();
}

}  // namespace satstereo
