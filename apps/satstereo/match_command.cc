// satstereo match LEFT RIGHT --out DISP.tif [--method sgm|mgm|opencv-sgbm] [--disparity-range DMIN DMAX]
//                [a flag for every SgmOptions field] [--wls] ...
// Writes the left disparity (Float32 GeoTIFF, NaN = invalid) and its confidence beside it.

#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli_support.h"
#include "command.h"
#include "option_flags.h"
#include "run_options.h"
#include "satstereo/core/concurrent_tasks.h"
#include "satstereo/core/error.h"
#include "satstereo/core/log.h"
#include "satstereo/core/outputs_and_inputs.h"
#include "satstereo/io/geotiff_writer.h"
#include "satstereo/io/raster_dataset.h"
#include "satstereo/pipeline/threads.h"
#include "satstereo/sgm/opencv_sgbm.h"
#include "satstereo/sgm/sgm.h"
#include "satstereo/sgm/wls_filter.h"

namespace satstereo::cli {

namespace {

// A rectified image at its native depth, widened to 16 bits (exact for 8- and 16-bit data), and the
// validity mask from its nodata value when it has one.
struct MatchImage {
  Image<std::uint16_t> pixels;
  Image<std::uint8_t> valid;  // empty when the image has no nodata value
  std::optional<std::array<double, 6>> geotransform;
  std::string crs;
};

MatchImage ReadMatchImage(const std::string& path) {
  const RasterDataset raster(path);
  MatchImage m;
  const PixelType type = raster.pixel_type(1);
  if (type == PixelType::kUInt8) {
    const Image<std::uint8_t> narrow = raster.Read<std::uint8_t>(1);
    m.pixels.Reset(narrow.width(), narrow.height());
    for (int y = 0; y < narrow.height(); ++y) {
      for (int x = 0; x < narrow.width(); ++x) m.pixels.view()(x, y) = narrow.view()(x, y);
    }
  } else if (type == PixelType::kUInt16) {
    m.pixels = raster.Read<std::uint16_t>(1);
  } else {
    throw Error(ErrorCategory::kInvalidInput, path + ": " + EnumName(type) +
                                                  " pixels; matching takes 8- or 16-bit unsigned images (convert "
                                                  "with gdal_translate -ot UInt16, choosing the scaling yourself)");
  }
  if (const auto nodata = raster.nodata(1)) {
    m.valid = Image<std::uint8_t>(m.pixels.width(), m.pixels.height(), 1);
    for (int y = 0; y < m.pixels.height(); ++y) {
      for (int x = 0; x < m.pixels.width(); ++x) m.valid.view()(x, y) = m.pixels.view()(x, y) != *nodata;
    }
  }
  m.geotransform = raster.geotransform();
  m.crs = raster.crs_wkt();
  return m;
}

std::string DefaultConfidencePath(const std::string& out) {
  const std::string stem = out.size() > 4 && out.substr(out.size() - 4) == ".tif" ? out.substr(0, out.size() - 4) : out;
  return stem + "_confidence.tif";
}

class MatchCommand : public Command {
 public:
  CLI::App* Register(CLI::App* app) override {
    CLI::App* c = app->add_subcommand(
        "match", "Dense disparity of a rectified pair (SGM or MGM on census and/or AD costs, WLS, semantic prior)");
    c->add_option("left", left_, "Rectified left image (8- or 16-bit)")->required()->check(kInputFile);
    c->add_option("right", right_, "Rectified right image, same size")->required()->check(kInputFile);
    c->add_option("--out", out_, "Left disparity, Float32 GeoTIFF (NaN = invalid); x_right = x_left - d")->required();
    c->add_option("--confidence", confidence_, "Confidence GeoTIFF (default: OUT with _confidence.tif)");
    c->add_option("--right-out", right_out_, "Also write the right disparity (integer, from the same costs)");
    c->add_option("--method", method_,
                  "sgm, mgm (Facciolo 2015; --paths 4 or 8 directions) or opencv-sgbm (OpenCV StereoSGBM "
                  "MODE_HH, the baseline)")
        ->check(CLI::IsMember({"sgm", "mgm", "opencv-sgbm"}));
    c->add_option("--disparity-range", range_, "DMIN DMAX, inclusive, may be negative (default -64 63)")->expected(2);
    AddOptionFlags(c, &sgm_, [](const char* key) {
      // The range is --disparity-range; --method also offers OpenCV's matcher.
      return std::strcmp(key, "min_disparity") != 0 && std::strcmp(key, "max_disparity") != 0 &&
             std::strcmp(key, "method") != 0;
    });
    c->get_option("--paths")->check(CLI::IsMember({4, 8, 16}));
    c->add_flag("--wls", wls_, "Edge-aware WLS filtering (OpenCV ximgproc) of the disparity");
    AddOptionFlags(c, &wls_options_, "wls-");
    c->add_option("--labels", labels_, "Left semantic labels (US3D codes, 8-bit): water invalid, label-aware costs")
        ->check(kInputFile);
    c->add_flag("--match-water", match_water_, "With --labels: match water like any surface");
    c->add_option("--threads", threads_, "Threads (OpenMP and OpenCV; default and 0: all)")->check(kThreadCount);
    AddCommonOptions(c, &common_);
    c->footer(
        "Images with a nodata value get a validity mask: no-data pixels are never matched and come out NaN.\n"
        "The output rasters keep the left image's georeferencing, if any.");
    return c;
  }

  void Run() override {
    InstallStderrLog(common_.quiet);
    UseThreads(threads_);
    if (range_.empty()) {
      range_ = {-64, 63};
      LogWarning("no --disparity-range given: searching [-64, 63]");
    }
    if (method_ != "opencv-sgbm") EnumFromName(method_, &sgm_.aggregation);  // --method checks the name
    if (sgm_.aggregation == Aggregation::kMgm) {
      if (sgm_.paths == 16) throw Error(ErrorCategory::kInvalidInput, "match: MGM runs 4 or 8 directions");
    }
    sgm_.min_disparity = range_[0];
    sgm_.max_disparity = range_[1];
    if (wls_options_.fill || wls_options_.keep_input) wls_ = true;
    std::string why;
    if (!sgm_.Check(&why)) throw Error(ErrorCategory::kInvalidInput, "match: " + why);
    if (wls_ && !wls_options_.Check(&why)) throw Error(ErrorCategory::kInvalidInput, "match: " + why);
    if (confidence_.empty()) confidence_ = DefaultConfidencePath(out_);
    CheckOutputsSpareInputs({out_, confidence_, right_out_}, {left_, right_, labels_});

    const MatchImage left = ReadMatchImage(left_);
    const MatchImage right = ReadMatchImage(right_);
    if (left.pixels.width() != right.pixels.width() || left.pixels.height() != right.pixels.height()) {
      throw Error(ErrorCategory::kInvalidInput,
                  left_ + " and " + right_ + " differ in size: match takes a rectified pair");
    }
    Image<std::uint8_t> labels;
    SemanticPrior prior;
    if (!labels_.empty()) {
      const RasterDataset raster(labels_);
      if (raster.pixel_type(1) != PixelType::kUInt8) {
        throw Error(ErrorCategory::kInvalidInput, labels_ + ": labels must be 8-bit (US3D class codes)");
      }
      labels = raster.Read<std::uint8_t>(1);
      if (labels.width() != left.pixels.width() || labels.height() != left.pixels.height()) {
        throw Error(ErrorCategory::kInvalidInput, labels_ + ": the label image is not the left image's size");
      }
      prior.labels = labels.view();
      prior.water_invalid = !match_water_;
    }
    ProgressLine line;
    line.quiet = common_.quiet;
    DisparityMaps maps;
    if (method_ == "opencv-sgbm") {
      OpenCvSgbmOptions cv;
      cv.min_disparity = sgm_.min_disparity;
      cv.max_disparity = sgm_.max_disparity;
      maps = MatchOpenCvSgbm(left.pixels.view(), right.pixels.view(), cv);
    } else {
      maps = MatchStereo(left.pixels.view(), right.pixels.view(), sgm_, left.valid.view(), right.valid.view(),
                         Progress(&StderrProgress, &line), nullptr, labels_.empty() ? nullptr : &prior);
    }
    WlsSummary wls;
    if (wls_) {
      wls =
          ApplyWls(left.pixels.view(), sgm_.min_disparity, sgm_.max_disparity, wls_options_, &maps, left.valid.view());
    }

    GeoReference geo;
    if (left.geotransform) geo.geotransform = *left.geotransform;
    geo.crs = left.crs;
    GeoTiffOptions options;
    options.nodata = std::nan("");
    options.metadata = {
        {"SATSTEREO_DISPARITY_CONVENTION", "x_right = x_left - d"},
        {"SATSTEREO_DISPARITY_RANGE", std::to_string(sgm_.min_disparity) + " " + std::to_string(sgm_.max_disparity)}};
    GeoTiffOptions confidence_options;
    confidence_options.metadata = {{"SATSTEREO_CONFIDENCE",
                                    "(second - best) / second of the aggregated costs; "
                                    "0 invalid, -1 filled"}};
    // The files are independent: written side by side.
    std::vector<std::function<void()>> writes = {
        [&] { WriteGeoTiff<float>(out_, ImageView<const float>(maps.left.view()), geo, options); },
        [&] {
          WriteGeoTiff<float>(confidence_, ImageView<const float>(maps.confidence.view()), geo, confidence_options);
        }};
    if (!right_out_.empty()) {
      writes.push_back(
          [&] { WriteGeoTiff<float>(right_out_, ImageView<const float>(maps.right.view()), geo, options); });
    }
    RunConcurrently(writes);

    const MatchSummary& s = maps.summary;
    if (common_.json) {
      std::cout << nlohmann::json{{"disparity", out_},
                                  {"confidence", confidence_},
                                  {"method", method_},
                                  {"width", s.width},
                                  {"height", s.height},
                                  {"disparity_range", {sgm_.min_disparity, sgm_.max_disparity}},
                                  {"valid_pixels", s.valid_pixels + wls.filled_pixels},  // in the output
                                  {"matched_pixels", s.valid_pixels},                    // before WLS filling
                                  {"lr_rejected", s.lr_rejected},
                                  {"uniqueness_rejected", s.uniqueness_rejected},
                                  {"range_end_rejected", s.range_end_rejected},
                                  {"speckle_rejected", s.speckle_rejected},
                                  {"filled_pixels", s.filled_pixels},
                                  {"wls", wls_},
                                  {"wls_filtered_pixels", wls.filtered_pixels},
                                  {"wls_filled_pixels", wls.filled_pixels},
                                  {"wls_plugin", wls.plugin},
                                  {"masked_pixels", s.masked_pixels},
                                  {"water_pixels", s.water_pixels},
                                  {"seconds", s.seconds},
                                  {"simd_target", s.simd_target}}
                       .dump(2)
                << "\n";
    } else if (!common_.quiet) {
      std::fprintf(stderr, "satstereo: match: %s\n", s.BriefReport().c_str());
    }
  }

 private:
  std::string left_, right_, out_, confidence_, right_out_;
  std::string method_ = "sgm";
  std::vector<int> range_;
  int threads_ = 0;
  std::string labels_;
  bool match_water_ = false;
  bool wls_ = false;
  WlsOptions wls_options_;
  SgmOptions sgm_;
  CommonOptions common_;
};

}  // namespace

std::unique_ptr<Command> MakeMatchCommand() { return std::make_unique<MatchCommand>(); }

}  // namespace satstereo::cli
