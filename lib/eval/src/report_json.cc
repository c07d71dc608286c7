#include "satstereo/eval/report_json.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "satstereo/core/atomic_output.h"
#include "satstereo/core/error.h"
#include "satstereo/draw/rgb_canvas.h"
#include "satstereo/io/geotiff_writer.h"
#include "satstereo/io/json_file.h"
#include "satstereo/io/options_json.h"

namespace satstereo {

namespace {

// 0 -> dark blue, then blue, cyan, yellow, red at 1.
std::array<unsigned char, 3> Ramp(double t) {
  static const double anchors[5][3] = {{0, 0, 130}, {0, 90, 255}, {0, 220, 220}, {255, 230, 0}, {220, 0, 0}};
  t = std::clamp(t, 0.0, 1.0) * 4;
  const int i = std::min(3, static_cast<int>(t));
  const double f = t - i;
  std::array<unsigned char, 3> c{};
  for (int k = 0; k < 3; ++k)
    c[k] = static_cast<unsigned char>(std::lround(anchors[i][k] + f * (anchors[i + 1][k] - anchors[i][k])));
  return c;
}

std::string Compact(double v) {
  char text[32];
  std::snprintf(text, sizeof(text), "%g", v);
  return text;
}

void Flatten(const nlohmann::json& j, const std::string& prefix, std::string* out) {
  if (j.is_object()) {
    for (const auto& [key, value] : j.items()) Flatten(value, prefix.empty() ? key : prefix + "." + key, out);
  } else if (j.is_array()) {
    for (std::size_t i = 0; i < j.size(); ++i) Flatten(j[i], prefix + "." + std::to_string(i), out);
  } else {
    *out += prefix + "," + (j.is_null() ? std::string() : j.is_string() ? j.get<std::string>() : j.dump()) + "\n";
  }
}

}  // namespace

nlohmann::json LossBudgetToJson(const LossBudget& b) {
  const auto steps = [](const std::vector<std::int64_t>& counts) {
    nlohmann::json out = nlohmann::json::object();
    for (int k = 0; k < kLossSteps && k < static_cast<int>(counts.size()); ++k) {
      out[LossStepName(static_cast<LossStep>(k))] = counts[static_cast<std::size_t>(k)];
    }
    return out;
  };
  nlohmann::json per_class = nlohmann::json::object();
  for (const auto& [c, counts] : b.class_steps) {
    per_class[std::to_string(c)] = {
        {"cells", b.class_cells.at(c)}, {"steps", steps(counts)}, {"some_pair_right", CellsSomePairGotRight(counts)}};
  }
  nlohmann::json pairs = nlohmann::json::array();
  for (const PairLosses& p : b.pairs) pairs.push_back(RecordToJson(p));
  return {{"cells", b.cells},
          {"steps", steps(b.steps)},
          {"some_pair_right", CellsSomePairGotRight(b.steps)},
          {"per_class", per_class},
          {"pairs", pairs},
          {"metrics", RecordToJson(b.metrics)},
          {"jobs", b.jobs},
          {"jobs_without_diagnostics", b.jobs_without_diagnostics},
          {"seconds", b.seconds}};
}

std::string MetricsCsv(const nlohmann::json& metrics) {
  std::string out = "metric,value\n";
  Flatten(metrics, "", &out);
  return out;
}

void WriteEvaluationReport(const std::string& dir, const nlohmann::json& metrics, const ReportMaps& maps) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw Error(ErrorCategory::kIo, dir + ": cannot create the report folder: " + ec.message());
  const std::filesystem::path d(dir);
  nlohmann::json with_scale = metrics;
  with_scale["report"] = {{"error_png_scale", {0, maps.scale}}, {"error_unit", maps.unit}};
  WriteJsonFile((d / "metrics.json").string(), with_scale);
  {
    const std::string path = (d / "metrics.csv").string();
    AtomicOutput output(path);
    {
      std::ofstream out(output.temp_path());
      out << MetricsCsv(with_scale);
      out.flush();
      if (!out) throw Error(ErrorCategory::kIo, path + ": cannot write (disk full?)");
    }
    output.Commit();
  }
  const int w = maps.abs_error.width, h = maps.abs_error.height;
  if (w > 0 && h > 0) {
    GeoTiffOptions cog;
    cog.nodata = std::numeric_limits<double>::quiet_NaN();
    GeoReference geo;
    if (maps.georeferenced) geo = GeoReference{maps.geotransform, maps.crs};
    WriteGeoTiff<float>((d / "error.tif").string(), maps.abs_error, geo, cog);
    // The same colour-mapped (black: not scored), as an RGB COG beside the values.
    RgbCanvas colours(w, h, {0, 0, 0});
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        const float e = maps.abs_error(x, y);
        if (std::isfinite(e)) colours.Set(x, y, Ramp(e / maps.scale));
      }
    }
    WriteGeoTiff<unsigned char>((d / "error_rgb.tif").string(),
                                {colours.red().view(), colours.green().view(), colours.blue().view()}, geo,
                                GeoTiffOptions{});
    // The map, then a colour bar 70 px to its right with its two end values.
    const int bar_h = std::max(h, 140);
    RgbCanvas png(w + 90, bar_h, {255, 255, 255});
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        const float e = maps.abs_error(x, y);
        png.Set(x, y, std::isfinite(e) ? Ramp(e / maps.scale) : std::array<unsigned char, 3>{0, 0, 0});
      }
    }
    const int top = 20, bottom = bar_h - 20;
    for (int y = top; y <= bottom; ++y)
      for (int x = w + 10; x < w + 28; ++x) png.Set(x, y, Ramp(static_cast<double>(bottom - y) / (bottom - top)));
    png.Text(w + 32, top - 4, Compact(maps.scale) + maps.unit, 2, {0, 0, 0});
    png.Text(w + 32, bottom - 6, "0", 2, {0, 0, 0});
    png.WritePng((d / "error.png").string());
  }
  if (!maps.confusion.empty()) {
    const int k = static_cast<int>(maps.classes.size()), cell = 40, margin = 40;
    RgbCanvas png(margin + (k + 1) * cell, margin + k * cell, {255, 255, 255});
    for (int row = 0; row < k; ++row) {
      std::int64_t total = 0;
      for (std::int64_t v : maps.confusion[row]) total += v;
      for (int col = 0; col <= k; ++col) {
        const double f = total ? static_cast<double>(maps.confusion[row][col]) / static_cast<double>(total) : 0.0;
        const std::array<unsigned char, 3> c{static_cast<unsigned char>(255 - 255 * f),
                                             static_cast<unsigned char>(255 - 225 * f),
                                             static_cast<unsigned char>(255 - 125 * f)};
        for (int y = 1; y < cell; ++y)
          for (int x = 1; x < cell; ++x) png.Set(margin + col * cell + x, margin + row * cell + y, c);
      }
      png.Text(4, margin + row * cell + 14, std::to_string(maps.classes[row]), 2, {0, 0, 0});
    }
    for (int col = 0; col <= k; ++col) {
      png.Text(margin + col * cell + 6, 14, col < k ? std::to_string(maps.classes[col]) : "ot", 2, {0, 0, 0});
    }
    png.WritePng((d / "confusion.png").string());
  }
}

}  // namespace satstereo
