// satstereo pairs IMAGE... [--aoi LON_MIN LAT_MIN LON_MAX LAT_MAX] [--height-range HMIN HMAX]
//                          [a flag for every PairSelectionOptions field: --max-pairs N, --min-angle D, ...] [--json]

#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "cli_support.h"
#include "command.h"
#include "option_flags.h"
#include "satstereo/mvs/pair_selection.h"
#include "satstereo/mvs/pair_selection_json.h"
#include "satstereo/mvs/view_files.h"

namespace satstereo::cli {

namespace {

class PairsCommand : public LeafCommand {
 public:
  PairsCommand()
      : LeafCommand("pairs", "Rank every pair of images for stereo, with the reasons (Facciolo et al. 2017)") {}

  void AddOptions(CLI::App* c) override {
    c->add_option("images", images_, "Images (IMAGE or IMAGE:RPCFILE), at least two")->required()->expected(2, -1);
    c->add_option("--aoi", aoi_, "LON_MIN LAT_MIN LON_MAX LAT_MAX (default: the images' common footprint)")
        ->expected(4);
    c->add_option("--height-range", heights_,
                  "HMIN HMAX of the AOI, ellipsoidal metres (default: the RPCs' mean height offset +- 50 m)")
        ->expected(2);
    AddOptionFlags(c, &options_, "");
    c->footer(
        "Cost (lower is better): intersection angle outside 10-30 deg (per 5 deg) + date gap (per 30 days, capped\n"
        "at 180) + month difference (0-6) + sun direction difference (per 10 deg) + 0.5 x larger incidence\n"
        "(per 10 deg). Rejected: overlap < min, incidence > max, angle outside [min, max].");
  }

  void Execute() override {
    std::vector<ViewInfo> views;
    for (const std::string& text : images_) views.push_back(ReadViewInfo(ParseImageSpec(text)));
    double hmin = 0, hmax = 0;
    if (heights_.empty()) {
      double mean = 0;
      for (const ViewInfo& v : views) mean += v.rpc.height_off / static_cast<double>(views.size());
      hmin = mean - 50;
      hmax = mean + 50;
    } else {
      hmin = heights_[0];
      hmax = heights_[1];
    }
    GroundVolume aoi = aoi_.empty() ? CommonFootprint(views, 0.5 * (hmin + hmax), hmin, hmax)
                                    : GroundVolume{aoi_[0], aoi_[2], aoi_[1], aoi_[3], hmin, hmax};
    const PairSelection selection = SelectPairs(views, aoi, options_);
    if (common_.json) {
      nlohmann::json out = PairSelectionToJson(selection, views);
      out["aoi"] = {aoi.min_lon_deg, aoi.min_lat_deg, aoi.max_lon_deg, aoi.max_lat_deg};
      out["height_range"] = {hmin, hmax};
      std::cout << out.dump(2) << "\n";
      return;
    }
    std::printf("AOI lon %.6f..%.6f lat %.6f..%.6f, heights %.1f..%.1f m; %zu pairs, %zu selected\n", aoi.min_lon_deg,
                aoi.max_lon_deg, aoi.min_lat_deg, aoi.max_lat_deg, hmin, hmax, selection.pairs.size(),
                selection.selected.size());
    std::printf("%4s  %-24s %-24s %6s %11s %7s %6s %5s %4s %6s %7s  %s\n", "rank", "first", "second", "angle",
                "incidence", "overlap", "days", "month", "leaf", "sun", "cost", "status");
    for (const PairFigures& f : selection.pairs) {
      const auto number = [](const auto& v, const char* format) {  // an optional figure, "-" when unknown
        char text[32];
        if (!v) return std::string("-");
        std::snprintf(text, sizeof(text), format, static_cast<double>(*v));
        return std::string(text);
      };
      char incidence[32];
      std::snprintf(incidence, sizeof(incidence), "%.1f/%.1f", f.incidence_first_deg, f.incidence_second_deg);
      const char* leaf = !f.leaf_change ? "-" : (*f.leaf_change ? "diff" : "same");
      std::printf("%4s  %-24s %-24s %6.1f %11s %6.0f%% %6s %5s %4s %6s %7.2f  %s\n",
                  f.rank > 0 ? std::to_string(f.rank).c_str() : "-", views[f.first].name.c_str(),
                  views[f.second].name.c_str(), f.intersection_deg, incidence, 100 * f.overlap,
                  number(f.gap_days, "%.0f").c_str(), number(f.month_difference, "%.0f").c_str(), leaf,
                  number(f.sun_angle_deg, "%.1f").c_str(), f.cost, f.reason.c_str());
    }
  }

 private:
  std::vector<std::string> images_;
  std::vector<double> aoi_, heights_;
  PairSelectionOptions options_;
};

}  // namespace

std::unique_ptr<Command> MakePairsCommand() { return std::make_unique<PairsCommand>(); }

}  // namespace satstereo::cli
