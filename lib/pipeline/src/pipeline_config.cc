#include "satstereo/pipeline/pipeline_config.h"

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <set>
#include <type_traits>
#include <vector>

#include "satstereo/core/check.h"
#include "satstereo/core/error.h"
#include "satstereo/sgm/sgm.h"

namespace satstereo {

namespace {

template <typename T>
struct IsVector : std::false_type {};
template <typename E>
struct IsVector<std::vector<E>> : std::true_type {};
template <typename T>
struct IsArray : std::false_type {};
template <typename E, std::size_t N>
struct IsArray<std::array<E, N>> : std::true_type {};

// Strict conversions of JSON values: an integer must be a JSON integer within its type's range (no
// fraction, no boolean, no wrap-around), a number a finite JSON number, a boolean a JSON boolean.
// False with *why ("must be ..., got ...") otherwise.
std::string Shown(const nlohmann::json& j) {
  std::string s = j.dump();
  return s.size() > 40 ? s.substr(0, 40) + "..." : s;
}

template <typename T>
bool Convert(const nlohmann::json& j, T* out, std::string* why) {
  if constexpr (std::is_same_v<T, bool>) {
    if (!j.is_boolean()) return CheckFailed(why, "must be true or false, got " + Shown(j));
    *out = j.get<bool>();
  } else if constexpr (std::is_integral_v<T>) {
    const bool fits = j.is_number_unsigned()  ? j.get<std::uint64_t>() <= std::uint64_t{std::numeric_limits<T>::max()}
                      : j.is_number_integer() ? j.get<std::int64_t>() >= std::int64_t{std::numeric_limits<T>::min()} &&
                                                    j.get<std::int64_t>() <= std::int64_t{std::numeric_limits<T>::max()}
                                              : false;
    if (!j.is_number_integer()) return CheckFailed(why, "must be a whole number, got " + Shown(j));
    if (!fits) {
      return CheckFailed(why, "must be a whole number in [" + std::to_string(std::numeric_limits<T>::min()) + ", " +
                                  std::to_string(std::numeric_limits<T>::max()) + "], got " + Shown(j));
    }
    *out = static_cast<T>(j.is_number_unsigned() ? static_cast<std::int64_t>(j.get<std::uint64_t>())
                                                 : j.get<std::int64_t>());
  } else if constexpr (std::is_floating_point_v<T>) {
    if (!j.is_number() || !std::isfinite(j.get<double>())) {
      return CheckFailed(why, "must be a finite number, got " + Shown(j));
    }
    *out = static_cast<T>(j.get<double>());
  } else if constexpr (std::is_same_v<T, std::string>) {
    if (!j.is_string()) return CheckFailed(why, "must be a string, got " + Shown(j));
    *out = j.get<std::string>();
  } else if constexpr (IsArray<T>::value) {
    if (!j.is_array() || j.size() != std::tuple_size_v<T>) {
      return CheckFailed(why, "must be a list of " + std::to_string(std::tuple_size_v<T>) + ", got " + Shown(j));
    }
    for (std::size_t i = 0; i < j.size(); ++i) {
      std::string sub;
      if (!Convert(j[i], &(*out)[i], &sub)) return CheckFailed(why, "[" + std::to_string(i) + "] " + sub);
    }
  } else {
    static_assert(IsVector<T>::value, "a type the configuration does not hold");
    if (!j.is_array()) return CheckFailed(why, "must be a list, got " + Shown(j));
    out->assign(j.size(), typename T::value_type{});
    for (std::size_t i = 0; i < j.size(); ++i) {
      std::string sub;
      if (!Convert(j[i], &(*out)[i], &sub)) return CheckFailed(why, "[" + std::to_string(i) + "] " + sub);
    }
  }
  return true;
}

// Reads the keys of one JSON object, each at most once, and refuses the keys nobody asked for.
class ObjectReader {
 public:
  ObjectReader(const nlohmann::json& object, std::string path, std::string source)
      : object_(object), path_(std::move(path)), source_(std::move(source)) {
    if (!object_.is_object()) Throw(path_.empty() ? "the configuration must be a JSON object" : "must be an object");
  }

  template <typename T>
  void Get(const char* key, T* value) {
    known_.insert(key);
    if (!object_.contains(key)) return;
    std::string why;
    T v{};
    if (!Convert(object_.at(key), &v, &why)) Throw(Name(key) + " " + why);
    *value = std::move(v);
  }
  template <typename T>
  void Get(const char* key, std::optional<T>* value) {
    known_.insert(key);
    if (!object_.contains(key) || object_.at(key).is_null()) return;
    T v{};
    Get(key, &v);
    *value = v;
  }
  const nlohmann::json* Child(const char* key) {
    known_.insert(key);
    return object_.contains(key) ? &object_.at(key) : nullptr;
  }
  std::string Name(const char* key) const { return path_.empty() ? key : path_ + "." + key; }
  void Finish() const {
    for (const auto& [key, value] : object_.items()) {
      if (!known_.count(key)) {
        Throw("unknown key \"" + (path_.empty() ? key : path_ + "." + key) + "\" (see README, Pipeline configuration)");
      }
    }
  }
  [[noreturn]] void Throw(const std::string& what) const {
    throw Error(ErrorCategory::kInvalidInput,
                source_ + ": " + (path_.empty() || what.rfind(path_, 0) == 0 ? "" : path_ + " ") + what);
  }

 private:
  const nlohmann::json& object_;
  std::string path_, source_;
  std::set<std::string> known_;
};

// A list of label codes (0 - 255) under `key`, `current` when absent.
std::vector<std::uint8_t> LabelCodes(ObjectReader& r, const char* key, const std::vector<std::uint8_t>& current) {
  std::vector<int> codes(current.begin(), current.end());
  r.Get(key, &codes);
  std::vector<std::uint8_t> out;
  for (const int code : codes) {
    if (code < 0 || code > 255)
      r.Throw(r.Name(key) + " holds " + std::to_string(code) + ", not a label code (0 - 255)");
    out.push_back(static_cast<std::uint8_t>(code));
  }
  return out;
}

}  // namespace

bool PipelineConfig::Check(std::string* why) const {
  if (images.size() < 2)
    return CheckFailed(why, "stereo needs at least two images, got " + std::to_string(images.size()));
  if (!labels.empty() && labels.size() != images.size()) {
    return CheckFailed(why, "give one label image per image (" + std::to_string(images.size()) + "), got " +
                                std::to_string(labels.size()));
  }
  if (aoi_lonlat && aoi_utm) return CheckFailed(why, "give aoi_lonlat or aoi_utm, not both");
  if (aoi_lonlat) {
    const auto& a = *aoi_lonlat;
    if (!(a[0] < a[2] && a[1] < a[3] && a[0] >= -180 && a[2] <= 180 && a[1] >= -90 && a[3] <= 90)) {
      return CheckFailed(why, "aoi_lonlat must be LON_MIN LAT_MIN LON_MAX LAT_MAX with min < max");
    }
  }
  if (aoi_utm && !((*aoi_utm)[0] < (*aoi_utm)[2] && (*aoi_utm)[1] < (*aoi_utm)[3])) {
    return CheckFailed(why, "aoi_utm must be E_MIN N_MIN E_MAX N_MAX with min < max");
  }
  if (aoi_utm && utm_epsg == 0) return CheckFailed(why, "aoi_utm needs utm_epsg (the zone of its coordinates)");
  if (utm_epsg != 0 && !((utm_epsg > 32600 && utm_epsg <= 32660) || (utm_epsg > 32700 && utm_epsg <= 32760))) {
    return CheckFailed(why, "utm_epsg must be a WGS84 UTM code (326zz or 327zz), got " + std::to_string(utm_epsg));
  }
  if (!(resolution_m >= 0 && resolution_m <= 1000)) {
    return CheckFailed(why, "resolution_m must be in (0, 1000], or 0 for the images' GSD");
  }
  if (height_range && !((*height_range)[0] < (*height_range)[1]))
    return CheckFailed(why, "height_range must be HMIN < HMAX");
  if (height_range && !dem.empty()) return CheckFailed(why, "give height_range or dem, not both");
  if (!geoid.empty() && dem.empty()) return CheckFailed(why, "geoid needs dem");
  if (!(height_margin_m >= 0)) return CheckFailed(why, "height_margin_m must be >= 0");
  for (const auto& p : pairs) {
    const int n = static_cast<int>(images.size());
    if (p[0] < 0 || p[1] < 0 || p[0] >= n || p[1] >= n || p[0] == p[1]) {
      return CheckFailed(why, "pairs must name two different images by index 0.." + std::to_string(n - 1));
    }
  }
  if (tile_size_px != 0 && (tile_size_px < 64 || tile_size_px > 8192)) {
    return CheckFailed(why, "tile_size_px must be 0 (automatic) or in [64, 8192]");
  }
  if (tile_overlap_px < 0 || tile_overlap_px > 512) return CheckFailed(why, "tile_overlap_px must be in [0, 512]");
  if (memory_budget_mb < 64) return CheckFailed(why, "memory_budget_mb must be >= 64");
  if (threads < 0) return CheckFailed(why, "threads must be >= 0");
  if (matching.method != "sgm" && matching.method != "mgm")
    return CheckFailed(why, "matching.method must be sgm or mgm");
  MatchingCost cost;
  if (!MatchingCostFromName(matching.cost, &cost))
    return CheckFailed(why, "matching.cost must be census5x5, census9x7, ad or census9x7+ad");
  if (matching.uniqueness_percent_many_pairs < 0 || matching.uniqueness_percent_many_pairs > 100)
    return CheckFailed(why, "matching.uniqueness_percent_many_pairs must be in [0, 100]");
  if (matching.many_pairs < 1) return CheckFailed(why, "matching.many_pairs must be >= 1");
  if (matching.strip_memory_mb < 0) return CheckFailed(why, "matching.strip_memory_mb must be >= 0");
  if (!(matching.p2_gamma >= 0.0 && matching.p2_gamma <= 1000.0))
    return CheckFailed(why, "matching.p2_gamma must be in [0, 1000] (0: constant P2)");
  std::string sub;
  if (!selection.Check(&sub)) return CheckFailed(why, "selection: " + sub);
  if (!triangulation.Check(&sub)) return CheckFailed(why, "triangulation: " + sub);
  if (!label_consistency.Check(&sub)) return CheckFailed(why, "label_consistency: " + sub);
  if (!fusion.Check(&sub)) return CheckFailed(why, "fusion: " + sub);
  if (!flat_regions.Check(&sub)) return CheckFailed(why, "flat_regions: " + sub);
  return true;
}

PipelineConfig PipelineConfigFromJson(const nlohmann::json& json, const std::string& source) {
  PipelineConfig c;
  ObjectReader top(json, "", source);
  top.Get("images", &c.images);
  top.Get("labels", &c.labels);
  top.Get("aoi_lonlat", &c.aoi_lonlat);
  top.Get("aoi_utm", &c.aoi_utm);
  top.Get("utm_epsg", &c.utm_epsg);
  top.Get("resolution_m", &c.resolution_m);
  top.Get("height_range", &c.height_range);
  top.Get("dem", &c.dem);
  top.Get("geoid", &c.geoid);
  top.Get("height_margin_m", &c.height_margin_m);
  top.Get("pairs", &c.pairs);
  top.Get("tile_size_px", &c.tile_size_px);
  top.Get("tile_overlap_px", &c.tile_overlap_px);
  top.Get("memory_budget_mb", &c.memory_budget_mb);
  top.Get("threads", &c.threads);
  top.Get("pointing_correction", &c.pointing_correction);
  top.Get("write_cloud", &c.write_cloud);
  if (const nlohmann::json* s = top.Child("selection")) {
    ObjectReader r(*s, "selection", source);
    r.Get("min_intersection_deg", &c.selection.min_intersection_deg);
    r.Get("max_intersection_deg", &c.selection.max_intersection_deg);
    r.Get("max_incidence_deg", &c.selection.max_incidence_deg);
    r.Get("min_overlap", &c.selection.min_overlap);
    r.Get("max_pairs", &c.selection.max_pairs);
    r.Get("ideal_min_intersection_deg", &c.selection.ideal_min_intersection_deg);
    r.Get("ideal_max_intersection_deg", &c.selection.ideal_max_intersection_deg);
    r.Get("weight_angle", &c.selection.weight_angle);
    r.Get("max_gap_days", &c.selection.max_gap_days);
    r.Get("weight_gap", &c.selection.weight_gap);
    r.Get("weight_season", &c.selection.weight_season);
    r.Get("weight_sun", &c.selection.weight_sun);
    r.Get("weight_incidence", &c.selection.weight_incidence);
    r.Finish();
  }
  if (const nlohmann::json* m = top.Child("matching")) {
    ObjectReader r(*m, "matching", source);
    r.Get("method", &c.matching.method);
    r.Get("cost", &c.matching.cost);
    r.Get("paths", &c.matching.paths);
    r.Get("p1", &c.matching.p1);
    r.Get("p2", &c.matching.p2);
    r.Get("p2_gamma", &c.matching.p2_gamma);
    r.Get("refine_radius", &c.matching.refine_radius);
    r.Get("median_radius", &c.matching.median_radius);
    r.Get("lr_max_difference_px", &c.matching.lr_max_difference_px);
    r.Get("uniqueness_percent", &c.matching.uniqueness_percent);
    r.Get("uniqueness_percent_many_pairs", &c.matching.uniqueness_percent_many_pairs);
    r.Get("many_pairs", &c.matching.many_pairs);
    r.Get("speckle_max_size", &c.matching.speckle_max_size);
    r.Get("strip_memory_mb", &c.matching.strip_memory_mb);
    r.Get("use_labels", &c.matching.use_labels);
    r.Get("prior_water_invalid", &c.matching.prior_water_invalid);
    r.Get("prior_relax_boundaries", &c.matching.prior_relax_boundaries);
    r.Finish();
  }
  if (const nlohmann::json* t = top.Child("triangulation")) {
    ObjectReader r(*t, "triangulation", source);
    r.Get("max_residual_m", &c.triangulation.max_residual_m);
    r.Get("min_intersection_deg", &c.triangulation.min_intersection_deg);
    r.Get("refine_on_rpc", &c.triangulation.refine_on_rpc);
    r.Finish();
  }
  if (const nlohmann::json* l = top.Child("label_consistency")) {
    ObjectReader r(*l, "label_consistency", source);
    c.label_consistency.labels = LabelCodes(r, "labels", c.label_consistency.labels);
    r.Get("min_agreement", &c.label_consistency.min_agreement);
    r.Get("min_views", &c.label_consistency.min_views);
    r.Finish();
  }
  if (const nlohmann::json* f = top.Child("flat_regions")) {
    ObjectReader r(*f, "flat_regions", source);
    c.flat_regions.labels = LabelCodes(r, "labels", c.flat_regions.labels);
    r.Get("min_cells", &c.flat_regions.min_cells);
    r.Finish();
  }
  if (const nlohmann::json* f = top.Child("fusion")) {
    ObjectReader r(*f, "fusion", source);
    // Absent: the default of PipelineConfig (not the library's).
    std::string labels = c.fusion.label_fusion == LabelFusion::kWeightedVote ? "vote" : "median";
    r.Get("label_fusion", &labels);
    if (labels != "median" && labels != "vote") r.Throw("fusion.label_fusion must be \"median\" or \"vote\"");
    c.fusion.label_fusion = labels == "vote" ? LabelFusion::kWeightedVote : LabelFusion::kMedianSample;
    r.Get("min_points", &c.fusion.min_points);
    r.Get("min_neighbours", &c.fusion.min_neighbours);
    r.Get("support_below", &c.fusion.support_below);
    r.Get("co_register", &c.fusion.co_register);
    r.Get("max_shift_m", &c.fusion.max_shift_m);
    r.Get("fill_holes", &c.fusion.fill_holes);
    r.Get("max_hole_cells", &c.fusion.max_hole_cells);
    c.fusion.ground_labels = LabelCodes(r, "ground_labels", c.fusion.ground_labels);
    r.Get("ground_max_above_m", &c.fusion.ground_max_above_m);
    r.Get("ground_window_m", &c.fusion.ground_window_m);
    r.Get("height_from_label", &c.fusion.height_from_label);
    c.fusion.canopy_labels = LabelCodes(r, "canopy_labels", c.fusion.canopy_labels);
    r.Get("canopy_quantile", &c.fusion.canopy_quantile);
    r.Get("tile_cells", &c.fusion.tile_cells);
    r.Finish();
  }
  top.Finish();
  return c;
}

nlohmann::json PipelineConfigToJson(const PipelineConfig& c) {
  nlohmann::json j = {{"images", c.images},
                      {"labels", c.labels},
                      {"aoi_lonlat", c.aoi_lonlat ? nlohmann::json(*c.aoi_lonlat) : nlohmann::json(nullptr)},
                      {"aoi_utm", c.aoi_utm ? nlohmann::json(*c.aoi_utm) : nlohmann::json(nullptr)},
                      {"utm_epsg", c.utm_epsg},
                      {"resolution_m", c.resolution_m},
                      {"height_range", c.height_range ? nlohmann::json(*c.height_range) : nlohmann::json(nullptr)},
                      {"dem", c.dem},
                      {"geoid", c.geoid},
                      {"height_margin_m", c.height_margin_m},
                      {"pairs", c.pairs},
                      {"tile_size_px", c.tile_size_px},
                      {"tile_overlap_px", c.tile_overlap_px},
                      {"memory_budget_mb", c.memory_budget_mb},
                      {"threads", c.threads},
                      {"pointing_correction", c.pointing_correction},
                      {"write_cloud", c.write_cloud}};
  const PairSelectionOptions& s = c.selection;
  j["selection"] = {{"min_intersection_deg", s.min_intersection_deg},
                    {"max_intersection_deg", s.max_intersection_deg},
                    {"max_incidence_deg", s.max_incidence_deg},
                    {"min_overlap", s.min_overlap},
                    {"max_pairs", s.max_pairs},
                    {"ideal_min_intersection_deg", s.ideal_min_intersection_deg},
                    {"ideal_max_intersection_deg", s.ideal_max_intersection_deg},
                    {"weight_angle", s.weight_angle},
                    {"max_gap_days", s.max_gap_days},
                    {"weight_gap", s.weight_gap},
                    {"weight_season", s.weight_season},
                    {"weight_sun", s.weight_sun},
                    {"weight_incidence", s.weight_incidence}};
  const MatchingConfig& m = c.matching;
  j["matching"] = {{"method", m.method},
                   {"cost", m.cost},
                   {"paths", m.paths},
                   {"p1", m.p1},
                   {"p2", m.p2},
                   {"p2_gamma", m.p2_gamma},
                   {"refine_radius", m.refine_radius},
                   {"median_radius", m.median_radius},
                   {"lr_max_difference_px", m.lr_max_difference_px},
                   {"uniqueness_percent", m.uniqueness_percent},
                   {"uniqueness_percent_many_pairs", m.uniqueness_percent_many_pairs},
                   {"many_pairs", m.many_pairs},
                   {"speckle_max_size", m.speckle_max_size},
                   {"strip_memory_mb", m.strip_memory_mb},
                   {"use_labels", m.use_labels},
                   {"prior_water_invalid", m.prior_water_invalid},
                   {"prior_relax_boundaries", m.prior_relax_boundaries}};
  j["triangulation"] = {{"max_residual_m", c.triangulation.max_residual_m},
                        {"min_intersection_deg", c.triangulation.min_intersection_deg},
                        {"refine_on_rpc", c.triangulation.refine_on_rpc}};
  j["flat_regions"] = {{"labels", c.flat_regions.labels}, {"min_cells", c.flat_regions.min_cells}};
  const LabelConsistencyOptions& l = c.label_consistency;
  j["label_consistency"] = {{"labels", l.labels}, {"min_agreement", l.min_agreement}, {"min_views", l.min_views}};
  j["fusion"] = {{"label_fusion", c.fusion.label_fusion == LabelFusion::kWeightedVote ? "vote" : "median"},
                 {"min_points", c.fusion.min_points},
                 {"min_neighbours", c.fusion.min_neighbours},
                 {"support_below", c.fusion.support_below},
                 {"co_register", c.fusion.co_register},
                 {"max_shift_m", c.fusion.max_shift_m},
                 {"fill_holes", c.fusion.fill_holes},
                 {"max_hole_cells", c.fusion.max_hole_cells},
                 {"ground_labels", c.fusion.ground_labels},
                 {"ground_max_above_m", c.fusion.ground_max_above_m},
                 {"ground_window_m", c.fusion.ground_window_m},
                 {"height_from_label", c.fusion.height_from_label},
                 {"canopy_labels", c.fusion.canopy_labels},
                 {"canopy_quantile", c.fusion.canopy_quantile},
                 {"tile_cells", c.fusion.tile_cells}};
  return j;
}

}  // namespace satstereo
