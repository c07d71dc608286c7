#include "satstereo/eval/visibility_maps.h"

#include <filesystem>
#include <nlohmann/json.hpp>

#include "satstereo/core/error.h"
#include "satstereo/io/json_file.h"
#include "satstereo/io/raster_dataset.h"

namespace satstereo {

namespace fs = std::filesystem;

int VisibilityMaps::ViewOfImage(const std::string& image) const {
  const std::string name = fs::path(image.substr(0, image.find(':'))).filename().string();
  for (std::size_t v = 0; v < images.size(); ++v) {
    if (images[v] == name) return static_cast<int>(v);
  }
  return -1;
}

VisibilityMaps ReadVisibilityMaps(const std::string& manifest, const std::string& run_report) {
  const nlohmann::json m = ReadJsonFile(manifest);
  if (!m.contains("views") || !m["views"].is_array() || m["views"].size() < 2) {
    throw Error(ErrorCategory::kInvalidInput, manifest + ": not a synth manifest with two views or more");
  }
  const fs::path folder = fs::path(manifest).parent_path();
  VisibilityMaps out;
  std::vector<Image<std::uint8_t>>& seen = out.seen_by_view;
  for (const nlohmann::json& v : m["views"]) {
    if (!v.contains("visible") || !v["visible"].is_string()) {
      throw Error(ErrorCategory::kInvalidInput,
                  manifest + ": view " + v.value("name", std::string("?")) +
                      " has no \"visible\" map (a manifest from before satstereo synth wrote them: make it again)");
    }
    if (v.contains("sunlit") && v["sunlit"].is_string()) {
      const RasterDataset lit((folder / v["sunlit"].get<std::string>()).string());
      out.sunlit_by_view.push_back(lit.Read<std::uint8_t>(1, PixelWindow{0, 0, lit.width(), lit.height()}));
    }
    out.views.push_back(v.value("name", std::string()));
    out.images.push_back(fs::path(v.value("image", std::string())).filename().string());
    const RasterDataset file((folder / v["visible"].get<std::string>()).string());
    seen.push_back(file.Read<std::uint8_t>(1, PixelWindow{0, 0, file.width(), file.height()}));
    if (seen.back().width() != seen.front().width() || seen.back().height() != seen.front().height()) {
      throw Error(ErrorCategory::kInvalidInput, manifest + ": the views' visibility maps differ in size");
    }
  }
  const int n = static_cast<int>(seen.size());
  if (static_cast<int>(out.sunlit_by_view.size()) != n) out.sunlit_by_view.clear();
  for (const Image<std::uint8_t>& lit : out.sunlit_by_view) {
    if (lit.width() != seen.front().width() || lit.height() != seen.front().height()) {
      throw Error(ErrorCategory::kInvalidInput,
                  manifest + ": a view's sunlit map differs in size from the visibility maps");
    }
  }
  if (run_report.empty()) {
    for (int a = 0; a < n; ++a) {
      for (int b = a + 1; b < n; ++b) out.pairs.push_back({a, b});
    }
  } else {
    const nlohmann::json r = ReadJsonFile(run_report);
    if (!r.contains("pairs") || !r["pairs"].is_array()) {
      throw Error(ErrorCategory::kInvalidInput, run_report + ": not a run's report (no \"pairs\")");
    }
    for (const nlohmann::json& p : r["pairs"]) {
      if (!p.value("selected", false)) continue;
      std::array<int, 2> pair{-1, -1};
      for (int k = 0; k < 2; ++k) {
        const std::string image = p.at("images").at(k).get<std::string>();
        pair[k] = out.ViewOfImage(image);
        if (pair[k] < 0) {
          throw Error(ErrorCategory::kInvalidInput,
                      run_report + ": the pair's image " + image + " is not a view of " + manifest);
        }
      }
      out.pairs.push_back(pair);
    }
  }
  const int width = seen.front().width(), height = seen.front().height();
  out.seen_by_pair = Image<std::uint8_t>(width, height, 0);
  out.seen_by_two = Image<std::uint8_t>(width, height, 0);
  const bool sunlit = !out.sunlit_by_view.empty();
  if (sunlit) out.sunlit_by_pair = Image<std::uint8_t>(width, height, 0);
  const auto both = [](const std::vector<Image<std::uint8_t>>& maps, int a, int b, int x, int y) {
    return maps[static_cast<std::size_t>(a)](x, y) != 0 && maps[static_cast<std::size_t>(b)](x, y) != 0;
  };
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      int views = 0;
      for (const Image<std::uint8_t>& s : seen) views += s(x, y) != 0;
      out.seen_by_two(x, y) = views >= 2;
      for (const auto& [a, b] : out.pairs) {
        if (!both(seen, a, b, x, y)) continue;
        out.seen_by_pair(x, y) = 1;
        if (!sunlit) break;
        if (both(out.sunlit_by_view, a, b, x, y)) {
          out.sunlit_by_pair(x, y) = 1;
          break;
        }
      }
    }
  }
  return out;
}

}  // namespace satstereo
