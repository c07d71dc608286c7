#include "satstereo/mvs/vertical_datum.h"

#include <proj.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <vector>

#include "satstereo/core/error.h"
#include "satstereo/geo/geoid.h"
#include "satstereo/geo/projected_crs.h"

namespace satstereo {

std::string VerticalDatum::Crs(const ProjectedCrs& crs) const {
  const std::string horizontal = "EPSG:" + std::to_string(crs.Epsg());
  return name == "egm96" ? horizontal + "+5773" : horizontal;
}

std::string VerticalDatum::HeightDescription() const {
  if (ellipsoidal()) return "height above the WGS 84 ellipsoid";
  if (name == "egm96") return "height above the EGM96 geoid";
  return "height above the geoid of " + std::filesystem::path(name).filename().string();
}

std::string VerticalDatum::GridPath() const {
  if (ellipsoidal()) return "";
  if (name != "egm96") return name;
  // PROJ's own search path (PROJ_DATA, then its installed data folder), ';'- or ':'-separated.
  const std::string search = proj_info().searchpath != nullptr ? proj_info().searchpath : "";
  std::size_t begin = 0;
  while (begin <= search.size()) {
    const std::size_t end = std::min(search.find_first_of(";:", begin), search.size());
    const std::filesystem::path candidate = std::filesystem::path(search.substr(begin, end - begin)) / kEgm96GridName;
    std::error_code ec;
    if (end > begin && std::filesystem::is_regular_file(candidate, ec)) return candidate.string();
    begin = end + 1;
  }
  throw Error(ErrorCategory::kIo, std::string("vertical datum egm96: PROJ's ") + kEgm96GridName +
                                      " is not in its data folders (" + search + "; apt-get install proj-data)");
}

struct GeoidOnGrid::Impl {
  FusionGrid grid;
  double min_e = 0, max_n = 0, spacing_m = 0;
  int cols = 0, rows = 0;  // lattice nodes
  std::vector<double> n;   // row-major
};

GeoidOnGrid::GeoidOnGrid(const VerticalDatum& datum, const FusionGrid& grid, int step)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.grid = grid;
  const GeoidGrid geoid(datum.GridPath());
  m.spacing_m = step * grid.resolution_m;
  // One node beyond each edge, so that points just outside the grid interpolate too.
  m.min_e = grid.min_e - m.spacing_m;
  m.max_n = grid.max_n + m.spacing_m;
  m.cols = (grid.width + step - 1) / step + 3;
  m.rows = (grid.height + step - 1) / step + 3;
  m.n.resize(static_cast<std::size_t>(m.cols) * m.rows);
  for (int r = 0; r < m.rows; ++r) {
    for (int c = 0; c < m.cols; ++c) {
      double lon = 0, lat = 0;
      grid.crs.Inverse({m.min_e + c * m.spacing_m, m.max_n - r * m.spacing_m}, &lon, &lat);
      m.n[static_cast<std::size_t>(r) * m.cols + c] = geoid.UndulationM(lon, lat);
    }
  }
}

GeoidOnGrid::~GeoidOnGrid() = default;

double GeoidOnGrid::UndulationM(double easting, double northing) const {
  const Impl& m = *impl_;
  const double x = std::clamp((easting - m.min_e) / m.spacing_m, 0.0, m.cols - 1.0);
  const double y = std::clamp((m.max_n - northing) / m.spacing_m, 0.0, m.rows - 1.0);
  const int c = std::min(static_cast<int>(x), m.cols - 2), r = std::min(static_cast<int>(y), m.rows - 2);
  const double fx = x - c, fy = y - r;
  const auto at = [&](int cc, int rr) { return m.n[static_cast<std::size_t>(rr) * m.cols + cc]; };
  return (1 - fy) * ((1 - fx) * at(c, r) + fx * at(c + 1, r)) + fy * ((1 - fx) * at(c, r + 1) + fx * at(c + 1, r + 1));
}

void GeoidOnGrid::ToOrthometric(FusedRasters* w) const {
  const FusionGrid& g = impl_->grid;
  for (int y = 0; y < w->dsm.height(); ++y) {
    const double northing = g.max_n - (w->row0 + y + 0.5) * g.resolution_m;
    for (int x = 0; x < w->dsm.width(); ++x) {
      float& h = w->dsm(x, y);
      if (!std::isfinite(h)) continue;
      const double easting = g.min_e + (w->col0 + x + 0.5) * g.resolution_m;
      h = static_cast<float>(h - UndulationM(easting, northing));
    }
  }
}

}  // namespace satstereo
