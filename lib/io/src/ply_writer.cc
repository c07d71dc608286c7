#include "satstereo/io/ply_writer.h"

#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <set>

#include "satstereo/core/atomic_output.h"
#include "satstereo/core/error.h"

namespace satstereo {

static_assert(std::endian::native == std::endian::little, "PlyWriter writes the host's bytes as little-endian");

namespace {

// The count is written with a fixed width (leading zeros are valid decimal for every PLY reader) so
// that it can be patched in place once the number of points is known.
constexpr int kCountWidth = 15;

// The small unsigned types by their sized names, which every reader knows (Open3D 0.16 drops a
// "ushort" property, meshio 7.0 refuses the file), the others by the PLY 1.0 names.
const char* PlyTypeName(PlyType type) {
  switch (type) {
    case PlyType::kUInt8: return "uint8";
    case PlyType::kUInt16: return "uint16";
    case PlyType::kInt32: return "int";
    case PlyType::kUInt32: return "uint";
    case PlyType::kFloat32: return "float";
    case PlyType::kFloat64: return "double";
  }
  return "?";
}

std::size_t PlyTypeSize(PlyType type) {
  switch (type) {
    case PlyType::kUInt8: return 1;
    case PlyType::kUInt16: return 2;
    case PlyType::kInt32:
    case PlyType::kUInt32:
    case PlyType::kFloat32: return 4;
    case PlyType::kFloat64: return 8;
  }
  return 0;
}

template <typename T>
void AppendInteger(double value, std::vector<unsigned char>* out) {
  T v = 0;
  if (!std::isnan(value)) {
    const double lo = static_cast<double>(std::numeric_limits<T>::min());
    const double hi = static_cast<double>(std::numeric_limits<T>::max());
    v = static_cast<T>(std::llround(std::fmin(std::fmax(value, lo), hi)));
  }
  unsigned char bytes[sizeof(T)];
  std::memcpy(bytes, &v, sizeof(T));
  out->insert(out->end(), bytes, bytes + sizeof(T));
}

template <typename T>
void AppendFloat(double value, std::vector<unsigned char>* out) {
  const T v = static_cast<T>(value);
  unsigned char bytes[sizeof(T)];
  std::memcpy(bytes, &v, sizeof(T));
  out->insert(out->end(), bytes, bytes + sizeof(T));
}

}  // namespace

struct PlyWriter::Impl {
  explicit Impl(const std::string& path) : output(path) {}
  AtomicOutput output;
  std::FILE* file = nullptr;
  long count_offset = 0;
  std::vector<unsigned char> buffer;
};

PlyWriter::PlyWriter(const std::string& path, std::vector<PlyProperty> properties,
                     const std::vector<std::string>& comments)
    : impl_(std::make_unique<Impl>(path)), properties_(std::move(properties)) {
  if (properties_.empty()) throw Error(ErrorCategory::kInvalidInput, path + ": a PLY vertex needs properties");
  std::set<std::string> names;
  for (const auto& p : properties_) {
    if (p.name.empty() || p.name.find_first_of(" \t\r\n") != std::string::npos || !names.insert(p.name).second) {
      throw Error(ErrorCategory::kInvalidInput, path + ": PLY property name '" + p.name +
                                                    "' is empty, has white "
                                                    "space or is repeated");
    }
  }
  impl_->file = std::fopen(impl_->output.temp_path().c_str(), "wb");
  if (impl_->file == nullptr) {
    throw Error(ErrorCategory::kIo, path + ": cannot create file: " + std::strerror(errno));
  }
  std::string header = "ply\nformat binary_little_endian 1.0\ncomment written by satstereo\n";
  for (const std::string& c : comments) {
    if (c.find_first_of("\r\n") != std::string::npos) {
      throw Error(ErrorCategory::kInvalidInput, path + ": a PLY comment cannot span lines");
    }
    header += "comment " + c + "\n";
  }
  header += "element vertex ";
  impl_->count_offset = static_cast<long>(header.size());
  header += std::string(kCountWidth, '0') + "\n";
  for (const auto& p : properties_) header += std::string("property ") + PlyTypeName(p.type) + " " + p.name + "\n";
  header += "end_header\n";
  if (std::fwrite(header.data(), 1, header.size(), impl_->file) != header.size()) {
    throw Error(ErrorCategory::kIo, path + ": cannot write the PLY header: " + std::strerror(errno));
  }
}

PlyWriter::~PlyWriter() {
  if (impl_ && impl_->file != nullptr) std::fclose(impl_->file);
}

void PlyWriter::AddPoint(std::span<const double> values) {
  if (values.size() != properties_.size()) {
    throw Error(ErrorCategory::kInvalidInput, impl_->output.final_path() + ": a point has " +
                                                  std::to_string(values.size()) + " values for " +
                                                  std::to_string(properties_.size()) + " PLY properties");
  }
  auto& buffer = impl_->buffer;
  for (std::size_t i = 0; i < values.size(); ++i) {
    switch (properties_[i].type) {
      case PlyType::kUInt8: AppendInteger<std::uint8_t>(values[i], &buffer); break;
      case PlyType::kUInt16: AppendInteger<std::uint16_t>(values[i], &buffer); break;
      case PlyType::kInt32: AppendInteger<std::int32_t>(values[i], &buffer); break;
      case PlyType::kUInt32: AppendInteger<std::uint32_t>(values[i], &buffer); break;
      case PlyType::kFloat32: AppendFloat<float>(values[i], &buffer); break;
      case PlyType::kFloat64: AppendFloat<double>(values[i], &buffer); break;
    }
  }
  ++count_;
  if (buffer.size() >= (1u << 20)) {
    if (std::fwrite(buffer.data(), 1, buffer.size(), impl_->file) != buffer.size()) {
      throw Error(ErrorCategory::kIo, impl_->output.final_path() + ": write failed: " + std::strerror(errno));
    }
    buffer.clear();
  }
}

std::size_t PlyWriter::record_bytes() const {
  std::size_t bytes = 0;
  for (const PlyProperty& p : properties_) bytes += PlyTypeSize(p.type);
  return bytes;
}

void PlyWriter::AddRecords(std::span<const unsigned char> records, std::int64_t count) {
  if (count < 0 || records.size() != static_cast<std::size_t>(count) * record_bytes()) {
    throw Error(ErrorCategory::kInvalidInput, impl_->output.final_path() + ": " + std::to_string(records.size()) +
                                                  " bytes are not " + std::to_string(count) + " PLY records");
  }
  auto& buffer = impl_->buffer;
  buffer.insert(buffer.end(), records.begin(), records.end());
  count_ += count;
  if (buffer.size() >= (1u << 20)) {
    if (std::fwrite(buffer.data(), 1, buffer.size(), impl_->file) != buffer.size()) {
      throw Error(ErrorCategory::kIo, impl_->output.final_path() + ": write failed: " + std::strerror(errno));
    }
    buffer.clear();
  }
}

void PlyWriter::Commit() {
  const std::string& path = impl_->output.final_path();
  auto& buffer = impl_->buffer;
  std::string count = std::to_string(count_);
  count = std::string(kCountWidth - count.size(), '0') + count;
  const bool ok = std::fwrite(buffer.data(), 1, buffer.size(), impl_->file) == buffer.size() &&
                  std::fseek(impl_->file, impl_->count_offset, SEEK_SET) == 0 &&
                  std::fwrite(count.data(), 1, count.size(), impl_->file) == count.size() &&
                  std::fflush(impl_->file) == 0;
  const int close_status = std::fclose(impl_->file);
  impl_->file = nullptr;
  if (!ok || close_status != 0) {
    throw Error(ErrorCategory::kIo, path + ": write failed (disk full?): " + std::strerror(errno));
  }
  buffer.clear();
  impl_->output.Commit();
}

}  // namespace satstereo
