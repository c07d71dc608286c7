#include "satstereo/pipeline/preview.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <string>
#include <vector>

#include "satstereo/core/label_codes.h"
#include "satstereo/draw/label_colors.h"
#include "satstereo/draw/rgb_canvas.h"

namespace satstereo {

namespace {

constexpr Rgb8 kChangeColour = {230, 0, 200};  // changed cells on the hillshade

// A round length of at most `max_m` metres: 1, 2 or 5 times a power of ten.
double RoundLength(double max_m) {
  const double p = std::pow(10.0, std::floor(std::log10(max_m)));
  for (const double f : {5.0, 2.0, 1.0}) {
    if (f * p <= max_m) return f * p;
  }
  return p;
}

int PreviewStep(int w, int h) { return std::max(1, (std::max(w, h) + 799) / 800); }

// A colour ramp for heights, t in [0, 1]: blue-green lowlands through yellow and brown to white
// tops, bright enough everywhere that the no-data red stands out.
Rgb8 ReliefColor(double t) {
  static constexpr double kStops[][4] = {
      {0.00, 40, 90, 160}, {0.25, 60, 160, 120}, {0.50, 230, 220, 100}, {0.75, 170, 110, 60}, {1.00, 250, 250, 250}};
  t = std::clamp(t, 0.0, 1.0);
  int k = 0;
  while (k < 3 && t > kStops[k + 1][0]) ++k;
  const double f = (t - kStops[k][0]) / (kStops[k + 1][0] - kStops[k][0]);
  Rgb8 c;
  for (int i = 0; i < 3; ++i) {
    c[i] = static_cast<unsigned char>(std::lround(kStops[k][i + 1] + f * (kStops[k + 1][i + 1] - kStops[k][i + 1])));
  }
  return c;
}

// The 2nd and 98th percentiles of the finite samples (the ramp's ends), or false when there are none.
bool ReliefRange(const Image<float>& dsm, int pw, int ph, double* low, double* high) {
  std::vector<float> heights;
  for (int y = 0; y < ph; ++y) {
    for (int x = 0; x < pw; ++x) {
      if (std::isfinite(dsm(x, y))) heights.push_back(dsm(x, y));
    }
  }
  if (heights.empty()) return false;
  const auto kth = [&](double q) {
    const auto k = heights.begin() + static_cast<std::ptrdiff_t>(q * static_cast<double>(heights.size() - 1));
    std::nth_element(heights.begin(), k, heights.end());
    return *k;
  };
  *low = kth(0.02);
  *high = kth(0.98);
  if (!(*high > *low)) *high = *low + 1.0;
  return true;
}

}  // namespace

PreviewSamples::PreviewSamples(const FusionGrid& grid)
    : step(PreviewStep(grid.width, grid.height)), grid_width(grid.width), grid_height(grid.height) {
  const int pw = (grid_width + step - 1) / step, ph = (grid_height + step - 1) / step;
  dsm = Image<float>(pw + 1, ph + 1, std::numeric_limits<float>::quiet_NaN());
  labels = Image<std::uint8_t>(pw + 1, ph + 1, kNoLabel);
  changed = Image<std::uint8_t>(pw + 1, ph + 1, 0);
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
  if (tile.change.empty()) return;
  // A change shows however small the preview: any changed cell marks its pixel.
  for (int y = 0; y < th; ++y) {
    for (int x = 0; x < tw; ++x) {
      if (tile.change(x, y) == 0) continue;
      const int i = (tile.col0 + x) / step, j = (tile.row0 + y) / step;
      if (i < changed.width() && j < changed.height()) changed(i, j) = 1;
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
  const int gap = 10;
  // Panels: the hillshade, the colour relief, and the labels when there are labels.
  const int panels = labels ? 3 : 2;
  const auto panel_x = [&](int panel) { return gap + panel * (pw + gap); };
  const int canvas_w = panels * pw + (panels + 1) * gap;
  // The labels present, and their legend's place under the labels panel: rows of entries, as many as
  // fit beside each other from the panel's left edge to the canvas's.
  std::map<std::uint8_t, int> present;
  if (labels) {
    for (int y = 0; y < ph; ++y) {
      for (int x = 0; x < pw; ++x) {
        if (r.labels(x, y) != kNoLabel) ++present[r.labels(x, y)];
      }
    }
  }
  struct LegendEntry {
    std::uint8_t code;
    std::string label;
    int x, row;
  };
  std::vector<LegendEntry> legend;
  int legend_x = panel_x(2), legend_row = 0;
  for (const auto& [code, count] : present) {
    const char* name = LabelName(code);
    const std::string label = name ? name : std::to_string(code);
    const int width = 16 + RgbCanvas::TextWidth(label, 2) + gap;
    if (legend_x + width > canvas_w && legend_x > panel_x(2)) {
      legend_x = panel_x(2);
      ++legend_row;
    }
    legend.push_back({code, label, legend_x, legend_row});
    legend_x += width;
  }
  const int legend_h = std::max(60, 24 * (legend_row + 1) + 12);
  RgbCanvas canvas(canvas_w, ph + 2 * gap + legend_h, {255, 255, 255});
  // Hillshade (sun at azimuth 315, elevation 45 degrees), no data in dark red.
  const double cell = grid.resolution_m * step;
  const double az = 315 * std::numbers::pi / 180, el = 45 * std::numbers::pi / 180;
  // The sun's unit vector (east, north, up).
  const double sun_e = std::cos(el) * std::sin(az), sun_n = std::cos(el) * std::cos(az), sun_z = std::sin(el);
  const auto at = [&](int px, int py) { return r.dsm(std::clamp(px, 0, pw), std::clamp(py, 0, ph)); };
  double low = 0, high = 1;
  const bool relief = ReliefRange(r.dsm, pw, ph, &low, &high);
  for (int y = 0; y < ph; ++y) {
    for (int x = 0; x < pw; ++x) {
      const float z = at(x, y);
      if (std::isnan(z)) {
        canvas.Set(panel_x(0) + x, gap + y, {90, 0, 0});
        canvas.Set(panel_x(1) + x, gap + y, {90, 0, 0});
        continue;
      }
      const auto value = [&](int dx, int dy) {
        const float v = at(x + dx, y + dy);
        return std::isnan(v) ? z : v;
      };
      const double dzdx = (value(1, 0) - value(-1, 0)) / (2 * cell);
      const double dzdy = (value(0, 1) - value(0, -1)) / (2 * cell);  // rows run south
      // Lambert: the sun against the unit normal, (-dz/de, -dz/dn, 1) = (-dzdx, dzdy, 1) normalized.
      const double shade = (sun_z - sun_e * dzdx + sun_n * dzdy) / std::sqrt(1 + dzdx * dzdx + dzdy * dzdy);
      const auto g = static_cast<unsigned char>(std::clamp(40.0 + 215.0 * std::max(0.0, shade), 0.0, 255.0));
      canvas.Set(panel_x(0) + x, gap + y, {g, g, g});
      if (relief) canvas.Set(panel_x(1) + x, gap + y, ReliefColor((z - low) / (high - low)));
    }
  }
  if (labels) {
    for (int y = 0; y < ph; ++y) {
      for (int x = 0; x < pw; ++x) canvas.Set(panel_x(2) + x, gap + y, LabelColor(r.labels(x, y)));
    }
  }
  // The cells that changed between the dates, in magenta on the hillshade.
  bool any_change = false;
  for (int y = 0; y < ph; ++y) {
    for (int x = 0; x < pw; ++x) {
      if (r.changed(x, y) == 0) continue;
      canvas.Set(panel_x(0) + x, gap + y, kChangeColour);
      any_change = true;
    }
  }
  const int y0 = ph + 2 * gap;
  // Under the hillshade, the scale bar: a round length of at most a third of the panel.
  const double bar_m = RoundLength(pw * cell / 3);
  const int bar_px = std::max(1, static_cast<int>(std::lround(bar_m / cell)));
  canvas.FillRect(panel_x(0), y0 + 4, bar_px, 6, {0, 0, 0});
  char text[64];
  std::snprintf(text, sizeof(text), "%g M", bar_m);
  canvas.Text(panel_x(0), y0 + 16, text, 2, {0, 0, 0});
  if (any_change) {
    canvas.FillRect(panel_x(0), y0 + 36, 12, 12, kChangeColour);
    canvas.Text(panel_x(0) + 16, y0 + 37, "CHANGED", 2, {0, 0, 0});
  }
  // Under the relief, its height legend: the ramp, and the heights at its ends.
  if (relief) {
    const int ramp_px = std::max(2, std::min(pw, 240));
    for (int i = 0; i < ramp_px; ++i) {
      canvas.FillRect(panel_x(1) + i, y0 + 4, 1, 10, ReliefColor(static_cast<double>(i) / (ramp_px - 1)));
    }
    std::snprintf(text, sizeof(text), "%.1f TO %.1f M", low, high);
    canvas.Text(panel_x(1), y0 + 20, text, 2, {0, 0, 0});
  }
  // Under the labels, the legend of the labels present.
  for (const LegendEntry& e : legend) {
    const int y = y0 + e.row * 24;
    canvas.FillRect(e.x, y + 2, 12, 12, LabelColor(e.code));
    canvas.Text(e.x + 16, y + 3, e.label, 2, {0, 0, 0});
  }
  canvas.WritePng(path);
}

}  // namespace satstereo
