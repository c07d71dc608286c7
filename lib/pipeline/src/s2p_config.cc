#include "satstereo/pipeline/s2p_config.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <stdexcept>

#include "satstereo/core/abbreviated.h"
#include "satstereo/core/error.h"
#include "satstereo/io/json_file.h"

namespace satstereo {

namespace {

namespace fs = std::filesystem;

[[noreturn]] void Refuse(const std::string& path, const std::string& key, const std::string& why) {
  throw Error(ErrorCategory::kInvalidInput, path + ": s2p key \"" + key + "\" " + why);
}

// A path of the file, relative to its folder unless absolute.
std::string NextTo(const std::string& config_path, const std::string& path) {
  const fs::path p(path);
  if (p.is_absolute()) return p.lexically_normal().string();
  return fs::absolute(fs::path(config_path).parent_path() / p).lexically_normal().string();
}

double Number(const nlohmann::json& j, const std::string& path, const std::string& key) {
  if (!j.is_number()) Refuse(path, key, "must be a number, not " + std::string(j.type_name()));
  return j.get<double>();
}

// "epsg:2154" / "EPSG:32631" -> the code; a UTM zone "31N" / "31s" -> 32631 / 32731. Whether the code
// is a CRS a grid can be in is PipelineConfig::Check's to say.
int EpsgOf(const nlohmann::json& j, const std::string& path, const std::string& key) {
  if (!j.is_string()) Refuse(path, key, "must be a string");
  std::string text = j.get<std::string>();
  for (char& c : text) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  int epsg = 0;
  try {
    if (key == "utm_zone") {
      const std::size_t end = text.find_first_not_of("0123456789");
      const int zone = std::stoi(text.substr(0, end));
      const std::string band = end == std::string::npos ? "" : text.substr(end);
      if (zone < 1 || zone > 60 || (band != "n" && band != "s")) throw std::invalid_argument(text);
      epsg = (band == "n" ? 32600 : 32700) + zone;
    } else {
      // The whole rest is the code: "epsg:32740abc" is no code.
      if (text.rfind("epsg:", 0) != 0) throw std::invalid_argument(text);
      const char* first = text.data() + 5;
      const char* last = text.data() + text.size();
      const auto [end, error] = std::from_chars(first, last, epsg);
      if (error != std::errc() || end != last || first == last) throw std::invalid_argument(text);
    }
  } catch (const std::exception&) {
    Refuse(path, key, "is not understood: " + j.get<std::string>());
  }
  if (epsg <= 0) Refuse(path, key, "is not understood: " + j.get<std::string>());
  return epsg;
}

}  // namespace

S2pConfig S2pConfigFromJson(const nlohmann::json& j, const std::string& path) {
  if (!j.is_object()) throw Error(ErrorCategory::kInvalidInput, path + ": an s2p configuration is a JSON object");
  S2pConfig out;
  PipelineConfig& c = out.config;
  if (!j.contains("images")) Refuse(path, "images", "is missing");
  const nlohmann::json& images = j["images"];
  if (!images.is_array()) Refuse(path, "images", "must be an array of {\"img\": PATH}");
  for (std::size_t i = 0; i < images.size(); ++i) {
    const std::string key = "images[" + std::to_string(i) + "]";
    const nlohmann::json& image = images[i];
    if (!image.is_object() || !image.contains("img") || !image["img"].is_string()) {
      Refuse(path, key, "must be an object with \"img\": PATH");
    }
    std::string spec = NextTo(path, image["img"].get<std::string>());
    if (image.contains("rpc")) {
      if (!image["rpc"].is_string()) Refuse(path, key + ".rpc", "must be the path of an RPC file");
      spec += ':';  // appended in two steps: GCC 12 warns (-Wrestrict) on ":" + a temporary
      spec += NextTo(path, image["rpc"].get<std::string>());
    }
    c.images.push_back(spec);
  }
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string& key = it.key();
    const nlohmann::json& v = it.value();
    if (key == "images") continue;
    if (key == "roi") {
      if (!v.is_object()) Refuse(path, key, "must be {\"x\", \"y\", \"w\", \"h\"}");
      std::array<double, 4> roi{};
      const char* names[] = {"x", "y", "w", "h"};
      for (int k = 0; k < 4; ++k) {
        if (!v.contains(names[k])) Refuse(path, key + "." + names[k], "is missing");
        roi[static_cast<std::size_t>(k)] = Number(v[names[k]], path, key + "." + names[k]);
      }
      c.roi_px = roi;
    } else if (key == "full_img") {
      if (!v.is_boolean()) Refuse(path, key, "must be true or false");
    } else if (key == "roi_geojson" || key == "roi_kml") {
      Refuse(path, key, "is not read by satstereo: give \"roi\" in pixels of the first image, or run with --aoi");
    } else if (key == "dsm_resolution") {
      c.resolution_m = Number(v, path, key);
    } else if (key == "tile_size") {
      // A hint: satstereo's tiles are at least 64 px. A number that is no tile side is refused (it
      // does not fit an int: converting it would be undefined).
      const double size = Number(v, path, key);
      if (!(size >= 1 && size <= 8192) || size != std::floor(size)) {
        Refuse(path, key, "must be a whole number of pixels in [1, 8192], got " + Abbreviated(v.dump(), 40));
      }
      c.tile_size_px = std::max(64, static_cast<int>(size));
    } else if (key == "out_dir") {
      if (!v.is_string()) Refuse(path, key, "must be a path");
      out.out_dir = NextTo(path, v.get<std::string>());
    } else if (key == "out_crs" || key == "utm_zone") {
      c.epsg = EpsgOf(v, path, key);
    } else {
      out.ignored.push_back(key);
    }
  }
  const bool full = j.contains("full_img") && j["full_img"].get<bool>();
  if (full) c.roi_px.reset();
  std::sort(out.ignored.begin(), out.ignored.end());
  std::string why;
  if (!c.Check(&why)) throw Error(ErrorCategory::kInvalidInput, path + ": " + why);
  return out;
}

bool LooksLikeS2pConfig(const nlohmann::json& j) {
  if (!j.is_object() || !j.contains("images") || !j["images"].is_array()) return false;
  for (const nlohmann::json& image : j["images"]) {
    if (image.is_object() && image.contains("img")) return true;
  }
  return false;
}

S2pConfig ReadS2pConfigFile(const std::string& path) { return S2pConfigFromJson(ReadJsonFile(path), path); }

}  // namespace satstereo
