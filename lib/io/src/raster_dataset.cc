#include "satstereo/io/raster_dataset.h"

#include <cpl_string.h>
#include <gdal.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <vector>

#include "gdal_session.h"
#include "satstereo/core/error.h"

namespace satstereo {

using internal::GdalErrorCapture;

struct RasterDataset::Impl {
  internal::GdalDatasetPtr dataset;
};

namespace {

// The strings of a GDAL string list, which is then freed (CSLDestroy).
std::vector<std::string> TakeStringList(char** list) {
  std::vector<std::string> out;
  for (char** s = list; s != nullptr && *s != nullptr; ++s) out.emplace_back(*s);
  CSLDestroy(list);
  return out;
}

// NITF 2.1 / NSIF 1.0 file header: FL (file length, 12 digits) sits at byte 342 (MIL-STD-2500C,
// Table A-1: the fields before it have fixed widths). A file shorter than FL is truncated.
constexpr std::size_t kNitf21FileLengthOffset = 342;
constexpr std::size_t kNitfFileLengthWidth = 12;

void CheckNitfLength(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char header[kNitf21FileLengthOffset + kNitfFileLengthWidth] = {};
  if (!in.read(header, sizeof(header))) return;  // GDAL already judged the header
  const std::string fhdr(header, 9);
  if (fhdr != "NITF02.10" && fhdr != "NSIF01.00") return;  // NITF 2.0 has another layout
  const std::string length_text(header + kNitf21FileLengthOffset, kNitfFileLengthWidth);
  char* end = nullptr;
  const unsigned long long declared = std::strtoull(length_text.c_str(), &end, 10);
  if (end == length_text.c_str() || declared == 999999999999ULL) return;  // FL unknown ("999...")
  std::error_code ec;
  const auto actual = std::filesystem::file_size(path, ec);
  if (!ec && actual < declared) {
    throw Error(ErrorCategory::kIo, path + ": truncated NITF: the file has " + std::to_string(actual) +
                                        " bytes but its header declares " + std::to_string(declared));
  }
}

}  // namespace

RasterDataset::RasterDataset(const std::string& path) : path_(path), impl_(std::make_unique<Impl>()) {
  internal::EnsureGdalRegistered();
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    throw Error(ErrorCategory::kIo, path + ": no such file");
  }
  if (std::filesystem::is_directory(path, ec)) {
    throw Error(ErrorCategory::kIo, path + ": is a directory, not an image");
  }
  // A named pipe (or a device) would block the open until something writes to it.
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw Error(ErrorCategory::kIo, path + ": not a regular file (a pipe or a device), not an image");
  }
  GdalErrorCapture errors;
  impl_->dataset.reset(GDALOpenEx(path.c_str(), GDAL_OF_RASTER | GDAL_OF_READONLY, nullptr, nullptr, nullptr));
  if (!impl_->dataset) {
    throw Error(ErrorCategory::kIo, path + ": not a raster GDAL can open" + errors.Suffix());
  }
  if (GDALGetRasterCount(impl_->dataset.get()) < 1) {
    throw Error(ErrorCategory::kIo, path + ": has no raster band");
  }
  if (driver_name() == "NITF") CheckNitfLength(path);
}

RasterDataset::~RasterDataset() = default;
RasterDataset::RasterDataset(RasterDataset&&) noexcept = default;
RasterDataset& RasterDataset::operator=(RasterDataset&&) noexcept = default;

std::string RasterDataset::driver_name() const {
  GDALDriverH driver = GDALGetDatasetDriver(impl_->dataset.get());
  return driver != nullptr ? GDALGetDriverShortName(driver) : "";
}

int RasterDataset::width() const { return GDALGetRasterXSize(impl_->dataset.get()); }
int RasterDataset::height() const { return GDALGetRasterYSize(impl_->dataset.get()); }
int RasterDataset::band_count() const { return GDALGetRasterCount(impl_->dataset.get()); }

void* RasterDataset::Band(int band) const {
  if (band < 1 || band > band_count()) {
    throw Error(ErrorCategory::kInvalidInput, path_ + ": band " + std::to_string(band) + " does not exist (it has " +
                                                  std::to_string(band_count()) + ")");
  }
  return GDALGetRasterBand(impl_->dataset.get(), band);
}

PixelType RasterDataset::pixel_type(int band) const {
  return internal::FromGdalType(GDALGetRasterDataType(static_cast<GDALRasterBandH>(Band(band))), path_);
}

int RasterDataset::bit_depth(int band) const {
  auto* h = static_cast<GDALRasterBandH>(Band(band));
  const int type_bits = static_cast<int>(PixelTypeSize(pixel_type(band)) * 8);
  auto parse = [type_bits](const char* text) -> int {
    if (text == nullptr) return 0;
    const int bits = std::atoi(text);
    return bits > 0 && bits <= type_bits ? bits : 0;
  };
  if (int bits = parse(GDALGetMetadataItem(h, "NBITS", "IMAGE_STRUCTURE")); bits > 0) return bits;
  if (int bits = parse(GDALGetMetadataItem(impl_->dataset.get(), "NITF_ABPP", nullptr)); bits > 0) return bits;
  return type_bits;
}

std::optional<double> RasterDataset::nodata(int band) const {
  int has = 0;
  const double value = GDALGetRasterNoDataValue(static_cast<GDALRasterBandH>(Band(band)), &has);
  if (!has) return std::nullopt;
  return value;
}

std::string RasterDataset::band_description(int band) const {
  const char* text = GDALGetDescription(static_cast<GDALRasterBandH>(Band(band)));
  return text != nullptr ? text : "";
}

std::string RasterDataset::band_unit(int band) const {
  const char* text = GDALGetRasterUnitType(static_cast<GDALRasterBandH>(Band(band)));
  return text != nullptr ? text : "";
}

std::vector<std::string> RasterDataset::category_names(int band) const {
  std::vector<std::string> names;
  char** list = GDALGetRasterCategoryNames(static_cast<GDALRasterBandH>(Band(band)));
  for (int i = 0; list != nullptr && list[i] != nullptr; ++i) names.emplace_back(list[i]);
  return names;
}

std::optional<std::array<double, 6>> RasterDataset::geotransform() const {
  std::array<double, 6> gt{};
  // GDAL returns the default (0,1,0,0,0,1) with CE_Failure when the file has none.
  if (GDALGetGeoTransform(impl_->dataset.get(), gt.data()) != CE_None) return std::nullopt;
  return gt;
}

std::string RasterDataset::crs_wkt() const {
  const char* wkt = GDALGetProjectionRef(impl_->dataset.get());
  return wkt != nullptr ? wkt : "";
}

std::vector<std::string> RasterDataset::files() const { return TakeStringList(GDALGetFileList(impl_->dataset.get())); }

std::map<std::string, std::string> RasterDataset::Metadata(const std::string& domain) const {
  std::map<std::string, std::string> out;
  char** items = GDALGetMetadata(impl_->dataset.get(), domain.empty() ? nullptr : domain.c_str());
  for (char** item = items; item != nullptr && *item != nullptr; ++item) {
    const std::string text(*item);
    const auto eq = text.find('=');
    if (eq == std::string::npos) {
      out[text] = "";
    } else {
      out[text.substr(0, eq)] = text.substr(eq + 1);
    }
  }
  return out;
}

std::vector<std::string> RasterDataset::MetadataDomains() const {
  return TakeStringList(GDALGetMetadataDomainList(impl_->dataset.get()));
}

void RasterDataset::ReadInto(int band, const PixelWindow& window, PixelType type, void* data, std::ptrdiff_t line_bytes,
                             bool convert) const {
  auto* h = static_cast<GDALRasterBandH>(Band(band));
  const PixelType native = pixel_type(band);
  if (!convert && native != type) {
    throw Error(ErrorCategory::kInvalidInput,
                path_ + ": band " + std::to_string(band) + " is " + EnumName(native) + ", not " + EnumName(type));
  }
  if (window.width < 0 || window.height < 0 || window.x < 0 || window.y < 0 ||
      window.x + static_cast<long long>(window.width) > width() ||
      window.y + static_cast<long long>(window.height) > height()) {
    throw Error(ErrorCategory::kNoOverlap, path_ + ": window (" + std::to_string(window.x) + ", " +
                                               std::to_string(window.y) + ", " + std::to_string(window.width) + " x " +
                                               std::to_string(window.height) + ") is not inside the " +
                                               std::to_string(width()) + " x " + std::to_string(height()) + " image");
  }
  if (window.width == 0 || window.height == 0) return;
  GdalErrorCapture errors;
  const CPLErr status =
      GDALRasterIOEx(h, GF_Read, window.x, window.y, window.width, window.height, data, window.width, window.height,
                     internal::ToGdalType(type), static_cast<GSpacing>(PixelTypeSize(type)), line_bytes, nullptr);
  if (status != CE_None) {
    throw Error(ErrorCategory::kIo, path_ + ": cannot read band " + std::to_string(band) +
                                        " (truncated or corrupt file?)" + errors.Suffix());
  }
}

void RasterDataset::CheckReadable() const {
  for (int band = 1; band <= band_count(); ++band) {
    const PixelType type = pixel_type(band);
    std::vector<unsigned char> row(static_cast<std::size_t>(width()) * PixelTypeSize(type));
    ReadInto(band, PixelWindow{0, height() - 1, width(), 1}, type, row.data(), static_cast<std::ptrdiff_t>(row.size()),
             false);
  }
}

}  // namespace satstereo
