#include "satstereo/pipeline/preview.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>

#include "satstereo/draw/label_colors.h"
#include "satstereo/draw/rgb_canvas.h"

namespace satstereo {

namespace {

const char* LabelName(std::uint8_t code) {
  switch (code) {
    case 2: return "ground";
    case 5: return "vegetation";
    case 6: return "building";
    case 9: return "water";
    case 17: return "bridge";
    case 65: return "unlabeled";
    default: return nullptr;
  }
}

// A round length of at most `max_m` metres: 1, 2 or 5 times a power of ten.
double RoundLength(double max_m) {
  const double p = std::pow(10.0, std::floor(std::log10(max_m)));
  for (const double f : {5.0, 2.0, 1.0}) {
    if (f * p <= max_m) return f * p;
  }
  return p;
}

int PreviewStep(int w, int h) { return std::max(1, (std::max(w, h) + 799) / 800); }

}  // namespace

PreviewSamples::PreviewSamples(const FusionGrid& grid)
    : step(PreviewStep(grid.width, grid.height)), grid_width(grid.width), grid_height(grid.height) {
  const int pw = (grid_width + step - 1) / step, ph = (grid_height + step - 1) / step;
  dsm = Image<float>(pw + 1, ph + 1, std::numeric_limits<float>::quiet_NaN());
  labels = Image<std::uint8_t>(pw + 1, ph + 1, kNoLabel);
}

void PreviewSamples::Take(const FusedRasters& tile) {
  const int tw = tile.dsm.width(), th = tile.dsm.height();
  for (int j = 0; j < dsm.height(); ++j) {
    const int y = std::min(j * step, grid_height - 1) - tile.row0;
    if (y < 0 || y >= th) continue;
    for (int i = 0; i < dsm.width(); ++i) {
      const int x = std::min(i * step, grid_width - 1) - tile.col0;
      if (x < 0 || x >= tw) continue;
      dsm(i, j) = tile.dsm(x, y);
      labels(i, j) = tile.labels(x, y);
    }
  }
}

void WritePreview(const std::string& path, const FusionGrid& grid, const FusedRasters& r, bool labels) {
  PreviewSamples samples(grid);
  samples.Take(r);
  WritePreview(path, grid, samples, labels);
}

void WritePreview(const std::string& path, const FusionGrid& grid, const PreviewSamples& r, bool labels) {
  const int step = r.step;  // grid cells per preview pixel
  const int pw = r.dsm.width() - 1, ph = r.dsm.height() - 1;
  const int gap = 10, legend_h = 60;
  const int panels = labels ? 2 : 1;
  RgbCanvas canvas(panels * pw + (panels + 1) * gap, ph + 2 * gap + legend_h, {255, 255, 255});
  // Hillshade (sun at azimuth 315, elevation 45 degrees), no data in dark red.
  const double cell = grid.resolution_m * step;
  const double az = 315 * std::numbers::pi / 180, el = 45 * std::numbers::pi / 180;
  const auto at = [&](int px, int py) { return r.dsm(std::clamp(px, 0, pw), std::clamp(py, 0, ph)); };
  for (int y = 0; y < ph; ++y) {
    for (int x = 0; x < pw; ++x) {
      const float z = at(x, y);
      if (std::isnan(z)) {
        canvas.Set(gap + x, gap + y, {90, 0, 0});
        continue;
      }
      const auto value = [&](int dx, int dy) {
        const float v = at(x + dx, y + dy);
        return std::isnan(v) ? z : v;
      };
      const double dzdx = (value(1, 0) - value(-1, 0)) / (2 * cell);
      const double dzdy = (value(0, 1) - value(0, -1)) / (2 * cell);  // rows run south
      const double slope = std::atan(std::hypot(dzdx, dzdy));
      const double aspect = std::atan2(dzdy, -dzdx);
      double shade = std::cos(el) * std::sin(slope) * std::cos(az - std::numbers::pi / 2 - aspect) +
                     std::sin(el) * std::cos(slope);
      const auto g = static_cast<unsigned char>(std::clamp(40.0 + 215.0 * std::max(0.0, shade), 0.0, 255.0));
      canvas.Set(gap + x, gap + y, {g, g, g});
    }
  }
  std::map<std::uint8_t, int> present;
  if (labels) {
    for (int y = 0; y < ph; ++y) {
      for (int x = 0; x < pw; ++x) {
        const std::uint8_t code = r.labels(x, y);
        canvas.Set(2 * gap + pw + x, gap + y, LabelColor(code));
        if (code != kNoLabel) ++present[code];
      }
    }
  }
  // Scale bar: a round length of at most a third of the panel.
  const double bar_m = RoundLength(pw * cell / 3);
  const int bar_px = std::max(1, static_cast<int>(std::lround(bar_m / cell)));
  const int y0 = ph + 2 * gap;
  canvas.FillRect(gap, y0 + 4, bar_px, 6, {0, 0, 0});
  char text[32];
  std::snprintf(text, sizeof(text), "%g M", bar_m);
  canvas.Text(gap, y0 + 16, text, 2, {0, 0, 0});
  // Legend of the labels present.
  int x = gap + std::max(bar_px, RgbCanvas::TextWidth(text, 2)) + 3 * gap;
  int row = 0;
  for (const auto& [code, count] : present) {
    const char* name = LabelName(code);
    const std::string label = name ? name : std::to_string(code);
    const int width = 16 + RgbCanvas::TextWidth(label, 2) + gap;
    if (x + width > canvas.width() && row == 0) {
      x = gap + std::max(bar_px, RgbCanvas::TextWidth(text, 2)) + 3 * gap;
      row = 1;
    }
    const int y = y0 + row * 24;
    canvas.FillRect(x, y + 2, 12, 12, LabelColor(code));
    canvas.Text(x + 16, y + 3, label, 2, {0, 0, 0});
    x += width;
  }
  canvas.WritePng(path);
}

}  // namespace satstereo
