#include "satstereo/io/rpc_io.h"
#include "satstereo/io/raster_dataset.h"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

#include "../rpc/gdal_rpc_reference.h"
#include "satstereo/core/error.h"
#include "satstereo/io/geotiff_writer.h"
#include "satstereo/io/png_writer.h"
#include "test_support.h"

namespace satstereo {
namespace {

namespace fs = std::filesystem;

// Worst projection difference between two models over a's validity volume.
double WorstDifference(const RpcModel& a, const RpcModel& b) {
  double worst = 0;
  for (int i = 0; i < 7; ++i)
    for (int j = 0; j < 7; ++j)
      for (int k = 0; k < 3; ++k) {
        const double lon = a.lon_off + a.lon_scale * (-1 + i / 3.0), lat = a.lat_off + a.lat_scale * (-1 + j / 3.0);
        const double h = a.height_off + a.height_scale * (k - 1.0);
        const ImagePoint p = a.Project(lon, lat, h), q = b.Project(lon, lat, h);
        worst = std::max({worst, std::abs(p.col - q.col), std::abs(p.row - q.row)});
      }
  return worst;
}

// Puts `rpc_file` beside a small image as `<name>` so that GDAL's own reader picks it up, and
// returns GDAL's RPC items for that image.
std::map<std::string, std::string> GdalReadsBesideAnImage(const test::TempDir& dir, const std::string& rpc_file,
                                                          const std::string& image_name, const std::string& rpc_name) {
  Image<unsigned char> pixels(8, 8, 1);
  GeoTiffOptions options;
  options.cloud_optimized = false;
  options.block_size = 16;
  WriteGeoTiff<unsigned char>(dir.File(image_name), pixels.view(), GeoReference{}, options);
  fs::copy_file(rpc_file, dir.File(rpc_name), fs::copy_options::overwrite_existing);
  return GdalRpcReference::ReadItems(dir.File(image_name));
}

TEST(RpcIo, TextFormatsParseAsGdalReadsThem) {
  // GDAL reads <basename>_rpc.txt beside an image (IKONOS-style text, units after the values).
  const char* const files[] = {"rpc_formats/rpcm/rpc_IKONOS.txt", "rpc_formats/rpcm/rpc_PLANET_L1A.txt",
                               "rpc_formats/rpcm/rpc_PLANET_L1B.txt",
                               "rpc_formats/rpcm/20191015_073816_ssc1d3_0011_basic_l1a_panchromatic_dn_RPC.TXT",
                               "whu_tlc_dev/rpc/0/base0126block0066.rpc"};
  for (const char* relative : files) {
    SATSTEREO_DATA_OR_SKIP(path, relative);
    test::TempDir dir;
    const RpcModel ours = ReadRpcFile(path);
    const auto gdal_items = GdalReadsBesideAnImage(dir, path, "img.tif", "img_rpc.txt");
    ASSERT_FALSE(gdal_items.empty()) << relative << ": GDAL did not read it";
    EXPECT_LT(WorstDifferenceFromGdal(ours, GdalRpcReference(gdal_items)), 1e-6) << relative;
  }
}

TEST(RpcIo, DigitalGlobeRpbParsesAsGdalReadsIt) {
  SATSTEREO_DATA_OR_SKIP(path, "rpc_formats/gdal/md_dg.RPB");
  test::TempDir dir;
  const RpcModel ours = ReadRpcFile(path);
  EXPECT_DOUBLE_EQ(ours.err_bias_m, 1.49);
  EXPECT_DOUBLE_EQ(ours.height_off, 95.0);
  const auto gdal_items = GdalReadsBesideAnImage(dir, path, "img.tif", "img.RPB");
  ASSERT_FALSE(gdal_items.empty());
  EXPECT_LT(WorstDifferenceFromGdal(ours, GdalRpcReference(gdal_items)), 1e-6);
}

TEST(RpcIo, DigitalGlobeXmlMatchesItsRpbValues) {
  const char* const files[] = {"rpc_formats/rpcm/rpc_WV1.xml", "rpc_formats/rpcm/rpc_WV2.xml",
                               "rpc_formats/rpcm/rpc_WV3.xml"};
  for (const char* relative : files) {
    SATSTEREO_DATA_OR_SKIP(path, relative);
    const RpcModel rpc = ReadRpcFile(path);
    EXPECT_GT(rpc.line_scale, 1000.0) << relative;
    EXPECT_EQ(rpc.line.den[0], 1.0) << relative;
    // The model must be usable: round trip at its centre.
    double lon = 0, lat = 0;
    rpc.Localize(rpc.samp_off, rpc.line_off, rpc.height_off, &lon, &lat);
    EXPECT_NEAR(lon, rpc.lon_off, rpc.lon_scale) << relative;
  }
  SATSTEREO_DATA_OR_SKIP(wv3, "rpc_formats/rpcm/rpc_WV3.xml");  // its <RPB> block says SATID WV01
  const RpcModel rpc = ReadRpcFile(wv3);
  EXPECT_DOUBLE_EQ(rpc.line_off, 11984.0);  // <LINEOFFSET>11984</LINEOFFSET>
  EXPECT_DOUBLE_EQ(rpc.samp_off, 17589.0);
  EXPECT_DOUBLE_EQ(rpc.err_bias_m, 14.99);
  EXPECT_DOUBLE_EQ(rpc.line.num[0], -3.450710e-03);
}

TEST(RpcIo, DimapXmlIsOneBasedAndEqualsTheOssimGeom) {
  // shareloc ships the same Pléiades RPCs as DIMAP v2 XML (1-based) and OSSIM geom (0-based).
  const std::pair<const char*, const char*> pairs[] = {
      {"shareloc_pleiades_wv3/phr_ventoux/RPC_PHR1B_P_201308051042194_SEN_690908101-001.XML",
       "shareloc_pleiades_wv3/phr_ventoux/left_image.geom"},
      {"shareloc_pleiades_wv3/phr_nice_rpc/RPC_PHR1B_P_201709281038045_SEN_PRG_FC_178608-001.XML",
       "shareloc_pleiades_wv3/phr_nice_rpc/PHR1B_P_201709281038045_SEN_PRG_FC_178608-001.geom"},
      {"shareloc_pleiades_wv3/phr_nice_rpc/RPC_PHR1B_P_201709281038393_SEN_PRG_FC_178609-001.XML",
       "shareloc_pleiades_wv3/phr_nice_rpc/PHR1B_P_201709281038393_SEN_PRG_FC_178609-001.geom"}};
  for (const auto& [xml_relative, geom_relative] : pairs) {
    SATSTEREO_DATA_OR_SKIP(xml, xml_relative);
    SATSTEREO_DATA_OR_SKIP(geom, geom_relative);
    const RpcModel a = ReadRpcFile(xml);
    const RpcModel b = ReadRpcFile(geom);
    EXPECT_NEAR(a.line_off, b.line_off, 1e-9) << xml_relative;
    EXPECT_NEAR(a.samp_off, b.samp_off, 1e-9) << xml_relative;
    EXPECT_LT(WorstDifference(a, b), 1e-6) << xml_relative;
    EXPECT_TRUE(a.inverse_lon.has_value()) << "the Direct_Model is kept for localization";
  }
  // The Nice tif carries 178609's RPC in GeoTIFF tags: the same model again, through GDAL.
  SATSTEREO_DATA_OR_SKIP(tif, "shareloc_pleiades_wv3/phr_nice_rpc/PHR1B_P_201709281038393_SEN_PRG_FC_178609-001.tif");
  SATSTEREO_DATA_OR_SKIP(xml609, pairs[2].first);
  EXPECT_LT(WorstDifference(ReadImageRpc(tif), ReadRpcFile(xml609)), 1e-3);
}

TEST(RpcIo, DimapDirectModelSpeedsLocalizationButDoesNotChangeIt) {
  SATSTEREO_DATA_OR_SKIP(xml, "rpc_formats/rpcm/rpc_PLEIADES.xml");
  const RpcModel with_inverse = ReadRpcFile(xml);
  ASSERT_TRUE(with_inverse.inverse_lon);
  RpcModel without = with_inverse;
  without.inverse_lon.reset();
  without.inverse_lat.reset();
  double a_lon = 0, a_lat = 0, b_lon = 0, b_lat = 0;
  with_inverse.Localize(1234.5, 16000.25, 100.0, &a_lon, &a_lat);
  without.Localize(1234.5, 16000.25, 100.0, &b_lon, &b_lat);
  EXPECT_NEAR(a_lon, b_lon, 1e-10);
  EXPECT_NEAR(a_lat, b_lat, 1e-10);
  SATSTEREO_DATA_OR_SKIP(spot, "rpc_formats/rpcm/rpc_SPOT6.xml");
  EXPECT_DOUBLE_EQ(ReadRpcFile(spot).samp_off, 10975.5);  // <SAMP_OFF>10976.5</SAMP_OFF>, 1-based
}

TEST(RpcIo, RpcmJson) {
  SATSTEREO_DATA_OR_SKIP(path, "rpc_formats/rpcm/JAX_068_001_RGB.json");
  const RpcModel rpc = ReadRpcFile(path);
  EXPECT_DOUBLE_EQ(rpc.line_off, 405.51806724276);
  EXPECT_DOUBLE_EQ(rpc.samp_scale, 383.009070557184);
  EXPECT_DOUBLE_EQ(rpc.height_off, -21.0);
  EXPECT_DOUBLE_EQ(rpc.line.num[1], 1.515268776621);
  // The footprint in the same file: its centre projects inside the 746 x 815 crop.
  const ImagePoint centre = rpc.Project(-81.66377836684407, 30.3487524532743, 0.0);
  EXPECT_GT(centre.col, 0.0);
  EXPECT_LT(centre.col, 746.0);
  EXPECT_GT(centre.row, 0.0);
  EXPECT_LT(centre.row, 815.0);
}

TEST(RpcIo, UnsupportedAndMalformedFilesNameTheProblem) {
  SATSTEREO_DATA_OR_SKIP(unsupported, "rpc_formats/rpcm/rpc_unsupported.xml");
  SATSTEREO_DATA_OR_SKIP(ikonos, "rpc_formats/rpcm/rpc_IKONOS.txt");
  SATSTEREO_DATA_OR_SKIP(dimap, "rpc_formats/rpcm/rpc_PLEIADES.xml");
  auto expect_error = [](const std::string& path, ErrorCategory category, const std::string& words) {
    try {
      ReadRpcFile(path);
      ADD_FAILURE() << path << ": expected an error";
    } catch (const Error& e) {
      EXPECT_EQ(e.category(), category) << e.what();
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(fs::path(path).filename().string()), std::string::npos) << e.what();
    }
  };
  expect_error(unsupported, ErrorCategory::kInvalidInput, "unsupported RPC XML (root element <VRTDataset>)");

  test::TempDir dir;
  std::ifstream in(ikonos);
  std::stringstream text;
  text << in.rdbuf();
  const std::string original = text.str();
  auto write = [&dir](const std::string& name, const std::string& content) {
    std::ofstream(dir.File(name)) << content;
    return dir.File(name);
  };
  std::string missing = original;
  missing.erase(missing.find("LINE_SCALE"),
                missing.find('\n', missing.find("LINE_SCALE")) - missing.find("LINE_SCALE") + 1);
  expect_error(write("missing_rpc.txt", missing), ErrorCategory::kMissingRpc, "LINE_SCALE is missing");
  std::string garbage = original;
  garbage.replace(garbage.find("+005124.00"), 10, "five-one-2");
  expect_error(write("garbage_rpc.txt", garbage), ErrorCategory::kInvalidInput, "is not a number");
  expect_error(write("truncated_rpc.txt", original.substr(0, original.size() / 2)), ErrorCategory::kMissingRpc,
               "is missing");
  // A key given twice (the last copy was taken silently).
  const std::size_t line_scale = original.find("LINE_SCALE");
  const std::string again = original.substr(line_scale, original.find('\n', line_scale) - line_scale + 1);
  expect_error(write("twice_rpc.txt", original + again), ErrorCategory::kMissingRpc, "LINE_SCALE is given twice");
  std::ifstream xml_in(dimap);
  std::stringstream xml;
  xml << xml_in.rdbuf();
  expect_error(write("cut.xml", xml.str().substr(0, xml.str().size() / 2)), ErrorCategory::kInvalidInput,
               "malformed XML");
  expect_error(write("empty.txt", ""), ErrorCategory::kInvalidInput, "empty");
  expect_error(dir.File("absent.txt"), ErrorCategory::kIo, "cannot read");
  // A named pipe blocked the open until something wrote to it.
  ASSERT_EQ(::mkfifo(dir.File("pipe_rpc.txt").c_str(), 0600), 0);
  expect_error(dir.File("pipe_rpc.txt"), ErrorCategory::kIo, "not a regular file");
  ASSERT_EQ(::mkfifo(dir.File("pipe.tif").c_str(), 0600), 0);
  EXPECT_TRUE(
      test::ThrowsError([&] { RasterDataset pipe(dir.File("pipe.tif")); }, ErrorCategory::kIo, {"not a regular file"}));
}

TEST(RpcIo, ImageWithoutRpcIsMissingRpc) {
  test::TempDir dir;
  Image<unsigned char> grey(8, 8, 1);
  WritePng(dir.File("plain.png"), {grey.view()});
  EXPECT_TRUE(test::ThrowsError([&] { ReadImageRpc(dir.File("plain.png")); }, ErrorCategory::kMissingRpc,
                                {"plain.png: the image has no RPC"}));
}

// GDAL reads an RPC00B field that is not a number as 0 (another camera, silently): the raw TRE is
// checked first, and the error names the field.
TEST(RpcIo, ANitfRpcCoefficientThatIsNotANumberIsRefused) {
  SATSTEREO_DATA_OR_SKIP(path, "shareloc_pleiades_wv3/wv3_nitf/wv3_20.NTF");
  test::TempDir dir;
  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  const std::size_t tre = bytes.find("RPC00B");
  ASSERT_NE(tre, std::string::npos);
  // After the tag (6) and the length (5): 81 characters of offsets and scales, then 12 per coefficient.
  bytes.replace(tre + 11 + 81 + 5 * 12, 12, "+ABCDEFGHIJK");
  std::ofstream(dir.File("garbled.ntf"), std::ios::binary) << bytes;
  try {
    ReadImageRpc(dir.File("garbled.ntf"));
    FAIL() << "read as another camera";
  } catch (const Error& e) {
    EXPECT_EQ(e.category(), ErrorCategory::kInvalidInput);
    EXPECT_NE(std::string(e.what()).find("garbled.ntf: the RPC00B TRE's LINE_NUM_COEFF_6 is not a number"),
              std::string::npos)
        << e.what();
  }
  EXPECT_NO_THROW(ReadImageRpc(path));
}

TEST(RpcIo, RpcTextAndGeoTiffTagsRoundTrip) {
  SATSTEREO_DATA_OR_SKIP(path, "shareloc_pleiades_wv3/wv3_nitf/wv3_20.NTF");
  const RpcModel rpc = ReadImageRpc(path);
  test::TempDir dir;
  WriteRpcText(dir.File("img_rpc.txt"), rpc);
  const RpcModel text = ReadRpcFile(dir.File("img_rpc.txt"));
  EXPECT_EQ(WorstDifference(rpc, text), 0.0);  // %.17g keeps every bit
  // GDAL reads the written _RPC.TXT beside an image as the same camera.
  Image<unsigned char> pixels(8, 8, 1);
  GeoTiffOptions plain;
  plain.cloud_optimized = false;
  plain.block_size = 16;
  WriteGeoTiff<unsigned char>(dir.File("img.tif"), pixels.view(), GeoReference{}, plain);
  EXPECT_LT(WorstDifferenceFromGdal(rpc, GdalRpcReference(dir.File("img.tif"))), 1e-6);
  // GeoTIFF RPC tags, in a COG.
  GeoTiffOptions options;
  options.rpc_metadata = RpcToGdalMetadata(rpc);
  WriteGeoTiff<unsigned char>(dir.File("tagged.tif"), pixels.view(), GeoReference{}, options);
  EXPECT_LT(WorstDifference(rpc, ReadImageRpc(dir.File("tagged.tif"))), 1e-9);
}

}  // namespace
}  // namespace satstereo
