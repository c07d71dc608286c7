#include "satstereo/io/las_writer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <vector>

#include "satstereo/core/atomic_output.h"
#include "satstereo/core/error.h"

namespace satstereo {

namespace {

constexpr std::uint16_t kHeaderSize = 375;  // LAS 1.4
constexpr std::uint16_t kVlrHeaderSize = 54;
constexpr std::uint8_t kPointFormat = 6;
constexpr std::uint16_t kPointRecordLength = 30;  // of format 6, without extra bytes
constexpr std::uint16_t kGlobalEncodingAdjustedGpsTime = 1u << 0;
constexpr std::uint16_t kGlobalEncodingWkt = 1u << 4;
constexpr std::uint16_t kWktRecordId = 2112;
constexpr std::uint16_t kExtraBytesRecordId = 4;
constexpr std::size_t kExtraBytesDescriptorSize = 192;
constexpr std::uint8_t kExtraBytesFloat = 9;  // the LAS 1.4 data type of a float32
constexpr std::size_t kRecordBufferBytes = std::size_t{1} << 20;

// Little-endian fields into a byte buffer (no struct padding, whatever the compiler).
class Bytes {
 public:
  template <typename T>
  void Put(T value) {
    unsigned char raw[sizeof(T)];
    std::memcpy(raw, &value, sizeof(T));
    bytes_.insert(bytes_.end(), raw, raw + sizeof(T));
  }
  // `text` in a field of `size` bytes, zero-padded (cut if longer).
  void PutText(const std::string& text, std::size_t size) {
    for (std::size_t i = 0; i < size; ++i) bytes_.push_back(i < text.size() ? static_cast<unsigned char>(text[i]) : 0);
  }
  void PutRaw(const unsigned char* data, std::size_t size) { bytes_.insert(bytes_.end(), data, data + size); }
  const std::vector<unsigned char>& data() const { return bytes_; }
  void clear() { bytes_.clear(); }

 private:
  std::vector<unsigned char> bytes_;
};

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};

}  // namespace

struct LasWriter::Impl {
  std::string path;
  LasWriterOptions options;
  AtomicOutput output;
  std::unique_ptr<std::FILE, FileCloser> file;
  std::uint32_t point_offset = 0;
  bool has_offset = false;
  std::array<double, 3> offset{0, 0, 0};
  std::array<double, 3> min{0, 0, 0}, max{0, 0, 0};
  std::uint64_t count = 0;
  bool ok = true;
  Bytes records;  // point records not yet written, up to kRecordBufferBytes

  explicit Impl(const std::string& p, const LasWriterOptions& o) : path(p), options(o), output(p) {}

  std::uint16_t RecordLength() const {
    return static_cast<std::uint16_t>(kPointRecordLength + 4 * options.extra_bytes.size());
  }
  std::uint32_t VlrCount() const { return (options.wkt.empty() ? 0 : 1) + (options.extra_bytes.empty() ? 0 : 1); }

  std::vector<unsigned char> Header() const {
    Bytes h;
    h.PutText("LASF", 4);
    h.Put<std::uint16_t>(0);  // file source ID
    h.Put<std::uint16_t>((options.wkt.empty() ? 0 : kGlobalEncodingWkt) |
                         (options.adjusted_standard_gps_time ? kGlobalEncodingAdjustedGpsTime : 0));
    h.PutText("", 16);  // project ID (GUID)
    h.Put<std::uint8_t>(1);
    h.Put<std::uint8_t>(4);
    h.PutText("satstereo", 32);  // system identifier
    h.PutText(options.generating_software, 32);
    int day = options.creation_day_of_year, year = options.creation_year;
    if (day == 0 || year == 0) {
      using namespace std::chrono;
      const auto today = floor<days>(system_clock::now());
      const year_month_day ymd{today};
      year = static_cast<int>(ymd.year());
      day = static_cast<int>((today - sys_days{ymd.year() / January / 1}).count()) + 1;
    }
    h.Put<std::uint16_t>(static_cast<std::uint16_t>(day));
    h.Put<std::uint16_t>(static_cast<std::uint16_t>(year));
    h.Put<std::uint16_t>(kHeaderSize);
    h.Put<std::uint32_t>(point_offset);
    h.Put<std::uint32_t>(VlrCount());
    h.Put<std::uint8_t>(kPointFormat);
    h.Put<std::uint16_t>(RecordLength());
    h.Put<std::uint32_t>(0);  // legacy point count: 0 for formats 6 - 10
    for (int i = 0; i < 5; ++i) h.Put<std::uint32_t>(0);
    for (int i = 0; i < 3; ++i) h.Put<double>(options.scale);
    for (int i = 0; i < 3; ++i) h.Put<double>(offset[i]);
    for (int i = 0; i < 3; ++i) {
      h.Put<double>(count > 0 ? max[i] : 0.0);
      h.Put<double>(count > 0 ? min[i] : 0.0);
    }
    h.Put<std::uint64_t>(0);  // start of waveform data
    h.Put<std::uint64_t>(0);  // start of the first EVLR
    h.Put<std::uint32_t>(0);  // EVLRs
    h.Put<std::uint64_t>(count);
    h.Put<std::uint64_t>(count);  // every point is return 1 of 1
    for (int i = 1; i < 15; ++i) h.Put<std::uint64_t>(0);
    return h.data();
  }

  void Write(const std::vector<unsigned char>& bytes) {
    ok = ok && std::fwrite(bytes.data(), 1, bytes.size(), file.get()) == bytes.size();
  }
  void WriteRecords() {
    Write(records.data());
    records.clear();
  }
};

LasWriter::LasWriter(const std::string& path, const LasWriterOptions& options)
    : impl_(std::make_unique<Impl>(path, options)) {
  if (!(std::isfinite(options.scale) && options.scale > 0)) {
    throw Error(ErrorCategory::kInvalidInput, path + ": the LAS scale must be finite and > 0");
  }
  if (options.extra_bytes.size() > kMaxLasExtraFields) {
    throw Error(ErrorCategory::kInvalidInput,
                path + ": more than " + std::to_string(kMaxLasExtraFields) + " extra fields per point");
  }
  for (const LasExtraField& f : options.extra_bytes) {
    if (f.name.empty() || f.name.size() > 32 || f.description.size() > 32) {
      throw Error(ErrorCategory::kInvalidInput, path +
                                                    ": an extra field's name or description does not fit LAS's 32 "
                                                    "characters: " +
                                                    f.name);
    }
  }
  Impl& m = *impl_;
  m.file.reset(std::fopen(m.output.temp_path().c_str(), "wb"));
  if (!m.file) throw Error(ErrorCategory::kIo, path + ": cannot create");
  m.point_offset = kHeaderSize;
  if (!options.wkt.empty()) {
    m.point_offset += kVlrHeaderSize + static_cast<std::uint32_t>(options.wkt.size() + 1);
  }
  if (!options.extra_bytes.empty()) {
    m.point_offset +=
        kVlrHeaderSize + static_cast<std::uint32_t>(kExtraBytesDescriptorSize * options.extra_bytes.size());
  }
  m.Write(m.Header());  // rewritten on Commit
  if (!options.wkt.empty()) {
    if (options.wkt.size() + 1 > std::numeric_limits<std::uint16_t>::max()) {
      throw Error(ErrorCategory::kInvalidInput, path + ": the CRS's WKT is too long for a LAS record");
    }
    Bytes vlr;
    vlr.Put<std::uint16_t>(0);  // reserved
    vlr.PutText("LASF_Projection", 16);
    vlr.Put<std::uint16_t>(kWktRecordId);
    vlr.Put<std::uint16_t>(static_cast<std::uint16_t>(options.wkt.size() + 1));
    vlr.PutText("OGC coordinate system WKT", 32);
    vlr.PutText(options.wkt, options.wkt.size() + 1);  // null-terminated
    m.Write(vlr.data());
  }
  if (!options.extra_bytes.empty()) {
    // LAS 1.4 R15, 2.5.2: one 192-byte descriptor per field; no options (no no-data, range, scale).
    Bytes vlr;
    vlr.Put<std::uint16_t>(0);  // reserved
    vlr.PutText("LASF_Spec", 16);
    vlr.Put<std::uint16_t>(kExtraBytesRecordId);
    vlr.Put<std::uint16_t>(static_cast<std::uint16_t>(kExtraBytesDescriptorSize * options.extra_bytes.size()));
    vlr.PutText("extra bytes", 32);
    for (const LasExtraField& f : options.extra_bytes) {
      vlr.PutText("", 2);  // reserved
      vlr.Put<std::uint8_t>(kExtraBytesFloat);
      vlr.Put<std::uint8_t>(0);  // options
      vlr.PutText(f.name, 32);
      vlr.PutText("", 4);             // unused
      vlr.PutText("", 5 * (8 + 16));  // no data, min, max, scale, offset, each with its deprecated 16 bytes
      vlr.PutText(f.description, 32);
    }
    m.Write(vlr.data());
  }
  if (!m.ok) throw Error(ErrorCategory::kIo, path + ": writing failed (disk full?)");
}

LasWriter::~LasWriter() = default;

void LasWriter::Add(const LasPoint& p) {
  Impl& m = *impl_;
  const double xyz[3] = {p.x, p.y, p.z};
  if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
    throw Error(ErrorCategory::kInvalidInput, m.path + ": a point with a non-finite coordinate");
  }
  if (!m.has_offset) {
    for (int i = 0; i < 3; ++i) m.offset[i] = std::floor(xyz[i] / 1000.0) * 1000.0;
    m.has_offset = true;
  }
  std::int32_t stored[3];
  for (int i = 0; i < 3; ++i) {
    const double steps = std::round((xyz[i] - m.offset[i]) / m.options.scale);
    if (!(steps >= std::numeric_limits<std::int32_t>::min() && steps <= std::numeric_limits<std::int32_t>::max())) {
      throw Error(ErrorCategory::kInvalidInput,
                  m.path + ": a point lies too far from the first one for LAS's 32-bit coordinates at this scale");
    }
    stored[i] = static_cast<std::int32_t>(steps);
    // The bounds are those of the stored values, as readers will see them.
    const double value = m.offset[i] + stored[i] * m.options.scale;
    m.min[i] = m.count == 0 ? value : std::min(m.min[i], value);
    m.max[i] = m.count == 0 ? value : std::max(m.max[i], value);
  }
  // The record, packed field by field (no struct padding, whatever the compiler).
  unsigned char record[kPointRecordLength + 4 * kMaxLasExtraFields];
  unsigned char* out = record;
  const auto put = [&out](const auto value) {
    std::memcpy(out, &value, sizeof(value));
    out += sizeof(value);
  };
  for (const std::int32_t v : stored) put(v);
  put(p.intensity);
  put(std::uint8_t{0x11});  // return 1 of 1
  put(std::uint8_t{0});     // classification flags, scanner channel, scan direction, edge of flight line
  put(p.classification);
  put(p.user_data);
  put(std::int16_t{0});  // scan angle
  put(p.point_source_id);
  put(p.gps_time);
  for (std::size_t k = 0; k < m.options.extra_bytes.size(); ++k) put(p.extra[k]);
  Bytes& r = m.records;
  r.PutRaw(record, m.RecordLength());
  ++m.count;
  if (r.data().size() >= kRecordBufferBytes) {
    m.WriteRecords();
    if (!m.ok) throw Error(ErrorCategory::kIo, m.path + ": writing failed (disk full?)");
  }
}

std::uint64_t LasWriter::point_count() const { return impl_->count; }

std::array<double, 3> LasWriter::offset() const { return impl_->offset; }

void LasWriter::Commit() {
  Impl& m = *impl_;
  m.WriteRecords();
  m.ok = m.ok && std::fseek(m.file.get(), 0, SEEK_SET) == 0;
  m.Write(m.Header());
  m.ok = m.ok && std::fflush(m.file.get()) == 0;
  if (std::fclose(m.file.release()) != 0) m.ok = false;
  if (!m.ok) throw Error(ErrorCategory::kIo, m.path + ": writing failed (disk full?)");
  m.output.Commit();
}

}  // namespace satstereo
