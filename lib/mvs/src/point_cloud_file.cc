#include "satstereo/mvs/point_cloud_file.h"

#include <bit>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>

#include "satstereo/core/atomic_output.h"
#include "satstereo/core/error.h"
#include "satstereo/core/huge_pages.h"

namespace satstereo {

static_assert(std::endian::native == std::endian::little, "point cloud files are little-endian");

namespace {

// Version 3: each point's change_only flag after its pair. Version 2 (read: the flags 0) had none;
// its header held the CRS's EPSG code (version 1's a UTM zone).
constexpr char kMagic[8] = {'S', 'S', 'P', 'C', 'L', 'D', '0', '3'};
constexpr char kMagicVersion2[8] = {'S', 'S', 'P', 'C', 'L', 'D', '0', '2'};

struct FileCloser {
  void operator()(std::FILE* f) const {
    if (f) std::fclose(f);
  }
};

template <typename T>
void WriteArray(std::FILE* f, const std::vector<T>& v, const std::string& path) {
  if (!v.empty() && std::fwrite(v.data(), sizeof(T), v.size(), f) != v.size()) {
    throw Error(ErrorCategory::kIo, path + ": cannot write the point cloud: " + std::strerror(errno));
  }
}

template <typename T>
void ReadArray(std::FILE* f, std::vector<T>* v, std::size_t n, const std::string& path) {
  ResizeOnHugePages(*v, n);
  if (n > 0 && std::fread(v->data(), sizeof(T), n, f) != n) {
    throw Error(ErrorCategory::kIo, path + ": the point cloud file is truncated");
  }
}

}  // namespace

void WritePointCloudFile(const std::string& path, const PointCloud& cloud) {
  AtomicOutput output(path);
  std::unique_ptr<std::FILE, FileCloser> f(std::fopen(output.temp_path().c_str(), "wb"));
  if (!f) throw Error(ErrorCategory::kIo, path + ": cannot create the file: " + std::strerror(errno));
  const std::int32_t crs[2] = {cloud.crs.Epsg(), 0};
  const std::uint64_t count = cloud.size();
  if (std::fwrite(kMagic, 1, sizeof(kMagic), f.get()) != sizeof(kMagic) ||
      std::fwrite(crs, sizeof(crs), 1, f.get()) != 1 || std::fwrite(&count, sizeof(count), 1, f.get()) != 1) {
    throw Error(ErrorCategory::kIo, path + ": cannot write the point cloud: " + std::strerror(errno));
  }
  WriteArray(f.get(), cloud.easting_m, path);
  WriteArray(f.get(), cloud.northing_m, path);
  WriteArray(f.get(), cloud.height_m, path);
  WriteArray(f.get(), cloud.label, path);
  WriteArray(f.get(), cloud.intensity, path);
  WriteArray(f.get(), cloud.confidence, path);
  WriteArray(f.get(), cloud.residual_m, path);
  WriteArray(f.get(), cloud.pair_id, path);
  WriteArray(f.get(), cloud.change_only, path);
  if (std::fclose(f.release()) != 0) {
    throw Error(ErrorCategory::kIo, path + ": cannot write the point cloud: " + std::strerror(errno));
  }
  output.Commit();
}

namespace {

struct FileHeader {
  std::int32_t crs[2] = {0, 0};
  std::uint64_t count = 0;
  bool version2 = false;  // no change_only flags
};

constexpr std::uint64_t kVersion2PointBytes = sizeof(PointCloud::easting_m[0]) + sizeof(PointCloud::northing_m[0]) +
                                              sizeof(PointCloud::height_m[0]) + sizeof(PointCloud::label[0]) +
                                              sizeof(PointCloud::intensity[0]) + sizeof(PointCloud::confidence[0]) +
                                              sizeof(PointCloud::residual_m[0]) + sizeof(PointCloud::pair_id[0]);
constexpr std::uint64_t kPointBytes = kVersion2PointBytes + sizeof(PointCloud::change_only[0]);

// Reads and checks the header of `f`, and that the file holds exactly its points (before anything is
// allocated for them); leaves `f` at the first array.
FileHeader ReadHeader(std::FILE* f, const std::string& path) {
  char magic[8];
  FileHeader h;
  const bool read = std::fread(magic, 1, sizeof(magic), f) == sizeof(magic);
  h.version2 = read && std::memcmp(magic, kMagicVersion2, 8) == 0;
  if (!read || (std::memcmp(magic, kMagic, 8) != 0 && !h.version2) || std::fread(h.crs, sizeof(h.crs), 1, f) != 1 ||
      std::fread(&h.count, sizeof(h.count), 1, f) != 1 || h.crs[0] <= 0 || h.crs[1] != 0) {
    throw Error(ErrorCategory::kIo, path + ": not a satstereo point cloud file");
  }
  const long header = std::ftell(f);
  if (std::fseek(f, 0, SEEK_END) != 0) {
    throw Error(ErrorCategory::kIo, path + ": cannot read the point cloud: " + std::strerror(errno));
  }
  const auto payload = static_cast<std::uint64_t>(std::ftell(f) - header);
  std::fseek(f, header, SEEK_SET);
  const std::uint64_t point_bytes = h.version2 ? kVersion2PointBytes : kPointBytes;
  if (h.count > payload / point_bytes || payload != h.count * point_bytes) {
    throw Error(ErrorCategory::kIo, path + ": the point cloud file is truncated or has trailing bytes (" +
                                        std::to_string(h.count) + " points, " + std::to_string(payload) + " bytes)");
  }
  return h;
}

}  // namespace

bool PointCloudFileHolds(const std::string& path, std::int64_t points) {
  std::unique_ptr<std::FILE, FileCloser> f(std::fopen(path.c_str(), "rb"));
  if (!f) return false;
  try {
    return ReadHeader(f.get(), path).count == static_cast<std::uint64_t>(points);
  } catch (const Error&) {
    return false;
  }
}

void ReadPointCloudFile(const std::string& path, PointCloud* out) {
  std::unique_ptr<std::FILE, FileCloser> f(std::fopen(path.c_str(), "rb"));
  if (!f) throw Error(ErrorCategory::kIo, path + ": cannot open the point cloud: " + std::strerror(errno));
  const FileHeader header = ReadHeader(f.get(), path);
  const std::int32_t* crs = header.crs;
  const std::uint64_t count = header.count;
  PointCloud& cloud = *out;
  try {
    cloud.crs = ProjectedCrs::FromEpsg(crs[0]);
  } catch (const Error& e) {
    throw Error(ErrorCategory::kIo, path + ": " + e.what());
  }
  const auto n = static_cast<std::size_t>(count);
  ReadArray(f.get(), &cloud.easting_m, n, path);
  ReadArray(f.get(), &cloud.northing_m, n, path);
  ReadArray(f.get(), &cloud.height_m, n, path);
  ReadArray(f.get(), &cloud.label, n, path);
  ReadArray(f.get(), &cloud.intensity, n, path);
  ReadArray(f.get(), &cloud.confidence, n, path);
  ReadArray(f.get(), &cloud.residual_m, n, path);
  ReadArray(f.get(), &cloud.pair_id, n, path);
  if (header.version2) {
    cloud.change_only.assign(n, 0);
  } else {
    ReadArray(f.get(), &cloud.change_only, n, path);
  }
}

PointCloud ReadPointCloudFile(const std::string& path) {
  PointCloud cloud;
  ReadPointCloudFile(path, &cloud);
  return cloud;
}

}  // namespace satstereo
