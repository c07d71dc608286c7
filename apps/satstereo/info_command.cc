// satstereo info IMAGE... [--json]: size, bands, bit depth, RPC, date, sun/satellite angles.

#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "cli_support.h"
#include "command.h"
#include "satstereo/io/image_metadata.h"
#include "satstereo/io/image_metadata_json.h"
#include "satstereo/io/rpc_io.h"

namespace satstereo::cli {

namespace {

std::string Degrees(const std::optional<double>& value) {
  if (!value) return "unknown";
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.2f deg", *value);
  return buffer;
}

void PrintText(const ImageMetadata& m) {
  std::printf("%s\n", m.path.c_str());
  std::printf("  driver       %s\n", m.driver.c_str());
  std::printf("  size         %d x %d, %d band%s, %s, %d significant bits\n", m.width, m.height, m.band_count,
              m.band_count == 1 ? "" : "s", EnumName(m.pixel_type), m.bit_depth);
  if (m.acquisition_time) {
    std::printf("  acquired     %s (%s)\n", m.acquisition_time->ToIso8601().c_str(), m.acquisition_time_source.c_str());
  } else {
    std::printf("  acquired     unknown\n");
  }
  std::printf("  sun          azimuth %s, elevation %s\n", Degrees(m.sun_azimuth_deg).c_str(),
              Degrees(m.sun_elevation_deg).c_str());
  std::printf("  satellite    obliquity %s\n", Degrees(m.satellite_obliquity_deg).c_str());
  if (m.has_rpc) {
    auto item = [&m](const char* key) {
      const auto it = m.rpc.find(key);
      return it != m.rpc.end() ? it->second : std::string("?");
    };
    const std::string from = m.rpc_source == "image" ? "yes" : "from " + m.rpc_source;
    std::printf("  RPC          %s (lon %s, lat %s, height %s +- %s m)\n", from.c_str(), item("LONG_OFF").c_str(),
                item("LAT_OFF").c_str(), item("HEIGHT_OFF").c_str(), item("HEIGHT_SCALE").c_str());
  } else {
    std::printf("  RPC          no RPC\n");
  }
  if (m.geotransform) {
    const auto& g = *m.geotransform;
    std::printf("  geotransform origin (%.6f, %.6f), pixel (%.6g, %.6g)%s\n", g[0], g[3], g[1], g[5],
                m.crs_wkt.empty() ? ", no CRS" : "");
  }
}

class InfoCommand : public LeafCommand {
 public:
  InfoCommand()
      : LeafCommand("info",
                    "Print size, bands, bit depth, RPC presence, acquisition date and sun/satellite angles of images") {
  }

  void AddOptions(CLI::App* command) override {
    command->add_option("images", images_, "Images (NITF, GeoTIFF, PNG, any GDAL raster)")->required();
    command
        ->add_option("--rpc", rpc_files_,
                     "External RPC file used instead of an image's own; repeat once per image, in the same order")
        ->check(kInputFile);
    command->callback([this] {
      if (!rpc_files_.empty() && rpc_files_.size() != images_.size()) {
        throw CLI::ValidationError("--rpc", "give one RPC file per image (" + std::to_string(images_.size()) +
                                                " image(s), " + std::to_string(rpc_files_.size()) + " --rpc)");
      }
    });
  }

  void Execute() override {
    // All images are read before anything is printed: a bad one fails the command without half a report.
    std::vector<ImageMetadata> all;
    for (std::size_t i = 0; i < images_.size(); ++i) {
      ImageMetadata m = ReadImageMetadata(images_[i]);
      if (!rpc_files_.empty()) {
        m.rpc = RpcToGdalMetadata(ReadRpcFile(rpc_files_[i]));
        m.has_rpc = true;
        m.rpc_source = rpc_files_[i];
      }
      all.push_back(std::move(m));
    }
    if (common_.json) {
      nlohmann::json images = nlohmann::json::array();
      for (const auto& m : all) images.push_back(ToJson(m));
      std::cout << nlohmann::json{{"images", images}}.dump(2) << "\n";
    } else {
      for (const auto& m : all) PrintText(m);
    }
  }

 private:
  std::vector<std::string> images_;
  std::vector<std::string> rpc_files_;
};

}  // namespace

std::unique_ptr<Command> MakeInfoCommand() { return std::make_unique<InfoCommand>(); }

}  // namespace satstereo::cli
