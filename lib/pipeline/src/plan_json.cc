#include "satstereo/pipeline/plan_json.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <set>
#include <tuple>

#include "input_fingerprint.h"
#include "satstereo/core/error.h"
#include "satstereo/io/json_file.h"
#include "satstereo/io/options_json.h"
#include "satstereo/mvs/pair_selection_json.h"
#include "satstereo/pipeline/pipeline_config_json.h"

namespace satstereo {

namespace fs = std::filesystem;

void to_json(nlohmann::json& j, const PointMatch& m) { j = {m.x1, m.y1, m.x2, m.y2, m.h}; }

void from_json(const nlohmann::json& j, PointMatch& m) {
  const auto v = j.get<std::array<double, 5>>();
  m = {v[0], v[1], v[2], v[3], v[4]};
}

void to_json(nlohmann::json& j, const ProjectedCrs& crs) { j = crs.Epsg(); }

void from_json(const nlohmann::json& j, ProjectedCrs& crs) { crs = ProjectedCrs::FromEpsg(j.get<int>()); }

nlohmann::json RunProvenanceToJson(const RunProvenance& p) { return RecordToJson(p); }

nlohmann::json PlannedPairsToJson(const std::vector<PlannedPair>& pairs) {
  nlohmann::json rows = nlohmann::json::array();
  for (const PlannedPair& pair : pairs) rows.push_back(RecordToJson(pair));
  return rows;
}

nlohmann::json PlanToJson(const RunPlan& p) { return RecordToJson(p); }

namespace {

[[noreturn]] void Malformed(const std::string& source, const std::string& what) {
  throw Error(ErrorCategory::kInvalidInput, source + ": " + what);
}

bool IsFolderName(const std::string& name) {
  return !name.empty() && name.find('/') == std::string::npos && name[0] != '.';
}

// A pair names two different images of the configuration.
void CheckPairs(const RunPlan& p, const std::string& source) {
  const int images = static_cast<int>(p.config.images.size());
  for (const PlannedPair& pair : p.pairs) {
    const PairFigures& f = pair.figures;
    if (f.first < 0 || f.first >= images || f.second < 0 || f.second >= images || f.first == f.second) {
      Malformed(source, "a pair names images " + std::to_string(f.first) + " and " + std::to_string(f.second) + " of " +
                            std::to_string(images));
    }
  }
}

// A job's id is its index, its images are its pair's (in either order: the rectification chooses the
// left view), its tile exists and its name is a unique folder name.
void CheckJobs(const RunPlan& p, const std::string& source) {
  std::set<std::string> names;
  for (std::size_t k = 0; k < p.jobs.size(); ++k) {
    const PlannedJob& job = p.jobs[k];
    const bool pair_known = job.pair >= 0 && job.pair < static_cast<int>(p.pairs.size());
    const PairFigures* pair = pair_known ? &p.pairs[static_cast<std::size_t>(job.pair)].figures : nullptr;
    const bool images_of_pair = pair && std::minmax(job.first, job.second) == std::minmax(pair->first, pair->second);
    if (job.id != static_cast<int>(k) || !images_of_pair || job.tile < 0 ||
        job.tile >= static_cast<int>(p.tiles.size()) || !IsFolderName(job.name)) {
      Malformed(source, "job " + std::to_string(k) + " is malformed");
    }
    if (!names.insert(job.name).second) Malformed(source, "two jobs are named " + job.name);
  }
}

// The fusion tiles of a plan cover its grid once: no cell in two tiles (each tile writes its own cells
// of the mosaic), none in no tile. Tile names are unique (each has a file), its jobs exist.
void CheckFusionTiles(const RunPlan& p, const std::string& source) {
  std::int64_t covered = 0;
  std::set<std::string> names;
  for (std::size_t k = 0; k < p.fusion_tiles.size(); ++k) {
    const FusionTilePlan& f = p.fusion_tiles[k];
    // In 64 bits: col0 + width must not wrap.
    const bool inside = f.col0 >= 0 && f.row0 >= 0 && f.width > 0 && f.height > 0 &&
                        std::int64_t{f.col0} + f.width <= p.grid.width &&
                        std::int64_t{f.row0} + f.height <= p.grid.height;
    bool jobs_known = std::set<int>(f.jobs.begin(), f.jobs.end()).size() == f.jobs.size();
    for (const int id : f.jobs) jobs_known = jobs_known && id >= 0 && id < static_cast<int>(p.jobs.size());
    if (f.id != static_cast<int>(k) || !inside || !jobs_known || !IsFolderName(f.name)) {
      Malformed(source, "fusion tile " + std::to_string(k) + " is malformed");
    }
    if (!names.insert(f.name).second) Malformed(source, "two fusion tiles are named " + f.name);
    covered += std::int64_t{f.width} * f.height;
  }
  // Tiles inside the grid whose areas sum to the grid's cover it once exactly when none overlap.
  std::vector<const FusionTilePlan*> by_row;
  for (const FusionTilePlan& f : p.fusion_tiles) by_row.push_back(&f);
  std::sort(by_row.begin(), by_row.end(), [](const FusionTilePlan* a, const FusionTilePlan* b) {
    return std::tie(a->row0, a->col0) < std::tie(b->row0, b->col0);
  });
  for (std::size_t a = 0; a < by_row.size(); ++a) {
    for (std::size_t b = a + 1; b < by_row.size() && by_row[b]->row0 < by_row[a]->row0 + by_row[a]->height; ++b) {
      const FusionTilePlan& x = *by_row[a];
      const FusionTilePlan& y = *by_row[b];
      if (x.col0 < y.col0 + y.width && y.col0 < x.col0 + x.width) {
        Malformed(source, "fusion tiles " + x.name + " and " + y.name + " overlap");
      }
    }
  }
  if (covered != std::int64_t{p.grid.width} * p.grid.height)
    Malformed(source, "the fusion tiles do not cover the grid");
}

}  // namespace

RunPlan PlanFromJson(const nlohmann::json& j, const std::string& source) {
  if (!j.is_object() || !j.contains("format_version") || !j["format_version"].is_number_integer()) {
    Malformed(source, "not a satstereo plan (no format_version)");
  }
  const int version = j["format_version"].get<int>();
  if (version != kPlanFormatVersion) {
    Malformed(source, "plan format version " + std::to_string(version) + ", this satstereo reads version " +
                          std::to_string(kPlanFormatVersion) + ": plan the run again");
  }
  RunPlan p;
  ReadRecordJson(j, &p, "", source);
  // A plan is validated as fully as a configuration: a value no job can run with fails here, once.
  if (std::string why; !p.config.Check(&why)) Malformed(source, "config: " + why);
  CheckPairs(p, source);
  CheckJobs(p, source);
  CheckFusionTiles(p, source);
  p.FreezeKeys();
  return p;
}

// The keys of what the jobs and fused tiles depend on: hashes of the plan's JSON.

namespace {

// The configuration without what no job reads (the settings of fusion and finish, the threads).
nlohmann::json JobOptionsJson(const PipelineConfig& config) {
  nlohmann::json c = PipelineConfigToJson(config);
  for (const char* key : {"threads", "write_cloud", "fusion", "flat_regions", "vertical_datum"}) c.erase(key);
  return c;
}

}  // namespace

std::string RunPlan::JobsKey() const {
  if (!jobs_key_.empty()) return jobs_key_;
  nlohmann::json j = PlanToJson(*this);
  j.erase("created");
  j.erase("seconds");
  j.erase("peak_rss_mb");
  j.erase("input_fingerprints");  // each job's own (JobInputsKey) decides
  j.erase("fusion_tiles");
  j["config"] = JobOptionsJson(config);
  return internal::HashHex(j.dump());
}

std::string RunPlan::OptionsKey() const {
  if (!options_key_.empty()) return options_key_;
  return internal::HashHex(JobOptionsJson(config).dump());
}

std::string RunPlan::JobKey(const PlannedJob& job) const {
  nlohmann::json j = {{"options", OptionsKey()},
                      {"name", job.name},
                      {"map", job.core_map},
                      {"images", {job.first, job.second}},
                      {"camera_fit_max_px", std::isfinite(job.camera_fit_max_px) ? nlohmann::json(job.camera_fit_max_px)
                                                                                 : nlohmann::json(nullptr)},
                      {"triangulate_on_rpc", job.triangulate_on_rpc},
                      {"epsg", grid.crs.Epsg()},
                      {"height_range", {min_h, max_h}},
                      {"camera_fit_target_px", camera_fit_target_px},
                      {"pairs", pairs.size()},
                      {"inputs", internal::JobInputsKey(input_fingerprints, job.first, job.second)}};
  if (jobs_use_run_heights) {
    j["jobs_use_run_heights"] = true;
    if (std::minmax(height_pair[0], height_pair[1]) == std::minmax(job.first, job.second)) {
      // The job starts from the plan's own SIFT matches (as plan.json writes them).
      j["height_pair"] = height_pair;
      j["height_matches"] = height_matches;
    }
  }
  // The label check reads every other view's labels and RPC.
  if (!config.labels.empty() && !config.label_consistency.labels.empty()) j["all_inputs"] = input_fingerprints;
  return internal::HashHex(j.dump());
}

std::string RunPlan::FusionKey() const {
  if (!fusion_key_.empty()) return fusion_key_;
  return internal::HashHex(JobsKey() + PipelineConfigToJson(config)["fusion"].dump());
}

void RunPlan::FreezeKeys() {
  jobs_key_.clear();
  fusion_key_.clear();
  options_key_.clear();
  options_key_ = OptionsKey();  // JobKey asks for it once per job
  const std::string jobs = JobsKey(), fusion = FusionKey();
  jobs_key_ = jobs;
  fusion_key_ = fusion;
}

// plan.json.

std::string PlanPath(const std::string& run_dir) { return (fs::path(run_dir) / "plan.json").string(); }

void WritePlanFile(const RunPlan& plan, const std::string& path) { WriteJsonFile(path, PlanToJson(plan)); }

RunPlan ReadPlanFile(const std::string& path) {
  return PlanFromJson(ReadJsonFile(path, "cannot read the plan (run `satstereo plan` first)"), path);
}

}  // namespace satstereo
