// satstereo info IMAGE... [--json]: size, bands, bit depth, RPC, date, sun/satellite angles.

#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "cli_support.h"
#include "command.h"
#include "satstereo/io/image_metadata.h"
#include "satstereo/io/image_metadata_json.h"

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
              m.band_count == 1 ? "" : "s", PixelTypeName(m.pixel_type), m.bit_depth);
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
    std::printf("  RPC          yes (lon %s, lat %s, height %s +- %s m)\n", item("LONG_OFF").c_str(),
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

class InfoCommand : public Command {
 public:
  CLI::App* Register(CLI::App* app) override {
    CLI::App* command = app->add_subcommand(
        "info", "Print size, bands, bit depth, RPC presence, acquisition date and sun/satellite angles of images");
    command->add_option("images", images_, "Images (NITF, GeoTIFF, PNG, any GDAL raster)")->required();
    AddCommonOptions(command, &common_);
    return command;
  }

  void Run() override {
    InstallStderrLog(common_.quiet);
    // All images are read before anything is printed: a bad one fails the command without half a report.
    std::vector<ImageMetadata> all;
    for (const std::string& path : images_) all.push_back(ReadImageMetadata(path));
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
  CommonOptions common_;
};

}  // namespace

std::unique_ptr<Command> MakeInfoCommand() { return std::make_unique<InfoCommand>(); }

}  // namespace satstereo::cli
