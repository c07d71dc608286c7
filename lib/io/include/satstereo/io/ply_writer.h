#pragma once

#include <cstdint>
#include <cstdio>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace satstereo {

// Sample types of PLY properties, written as uint8, uint16, int, uint, float and double.
enum class PlyType { kUInt8, kUInt16, kInt32, kUInt32, kFloat32, kFloat64 };

struct PlyProperty {
  std::string name;
  PlyType type;
};

// Streams a binary little-endian PLY point cloud ("element vertex"), one point at a time, so a city's
// cloud never has to sit in memory. Properties are free: typically x, y, z (Float64, as UTM
// coordinates need more than float precision) then per-point fields (label, confidence, ...).
// The vertex count is patched into the header on Commit(); the file appears only then.
class PlyWriter {
 public:
  // Throws Error(kIo) when the file cannot be created, Error(kInvalidInput) for no or duplicate
  // property names or names with white space.
  // `comments` become "comment ..." header lines (one line each), e.g. "crs EPSG:32631".
  PlyWriter(const std::string& path, std::vector<PlyProperty> properties,
            const std::vector<std::string>& comments = {});
  ~PlyWriter();
  PlyWriter(const PlyWriter&) = delete;
  PlyWriter& operator=(const PlyWriter&) = delete;

  // One value per property, in order; each is converted to the property's type (integers are
  // rounded and clamped to their range, NaN becomes 0 for integers).
  void AddPoint(std::span<const double> values);
  // `count` points already packed in the file's layout: the properties' types in order, little-endian,
  // record_bytes() each (for writers of millions of points that know their layout). Throws
  // Error(kInvalidInput) when the size does not match.
  void AddRecords(std::span<const unsigned char> records, std::int64_t count);
  std::size_t record_bytes() const;
  std::int64_t point_count() const { return count_; }
  const std::vector<PlyProperty>& properties() const { return properties_; }

  // Finishes the header and renames the file into place. Throws Error(kIo) on a write failure.
  void Commit();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::vector<PlyProperty> properties_;
  std::int64_t count_ = 0;
};

}  // namespace satstereo
