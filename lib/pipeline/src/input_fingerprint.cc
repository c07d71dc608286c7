#include "input_fingerprint.h"

#include <sys/stat.h>

#include <cstdint>
#include <cstdio>

#include "satstereo/io/raster_dataset.h"

namespace satstereo::internal {

namespace {

// "path size mtime_ns;" of a file, "path missing;" when it cannot be stat'ed.
std::string FileStamp(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return path + " missing;";
  const long long ns = static_cast<long long>(st.st_mtim.tv_sec) * 1000000000LL + st.st_mtim.tv_nsec;
  return path + " " + std::to_string(static_cast<long long>(st.st_size)) + " " + std::to_string(ns) + ";";
}

// Every file of a raster dataset, stamped.
std::string DatasetStamp(const std::string& path) {
  std::string out;
  for (const std::string& f : RasterDataset(path).files()) out += FileStamp(f);
  return out.empty() ? FileStamp(path) : out;
}

std::string Coefficients(const RpcModel& r) {
  std::string out;
  char number[32];
  const auto add = [&](double v) {
    std::snprintf(number, sizeof(number), "%.17g,", v);
    out += number;
  };
  for (const double v : {r.line_off, r.samp_off, r.lat_off, r.lon_off, r.height_off, r.line_scale, r.samp_scale,
                         r.lat_scale, r.lon_scale, r.height_scale}) {
    add(v);
  }
  for (const RationalPolynomial* p : {&r.line, &r.samp}) {
    for (const double v : p->num) add(v);
    for (const double v : p->den) add(v);
  }
  return out;
}

}  // namespace

std::string HashHex(const std::string& text) {
  std::uint64_t h = 1469598103934665603ull;
  for (const unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char out[17];
  std::snprintf(out, sizeof(out), "%016llx", static_cast<unsigned long long>(h));
  return out;
}

std::vector<std::string> ViewFingerprints(const PipelineConfig& config, const RunInputs& in) {
  std::string shared;
  if (!config.dem.empty()) shared += DatasetStamp(config.dem);
  if (!config.geoid.empty()) shared += FileStamp(config.geoid);
  std::vector<std::string> out;
  for (std::size_t v = 0; v < in.views.size(); ++v) {
    std::string text = shared + DatasetStamp(in.specs[v].image);
    if (!in.specs[v].rpc_file.empty()) text += FileStamp(in.specs[v].rpc_file);
    if (v < config.labels.size()) text += DatasetStamp(config.labels[v]);
    text += Coefficients(in.views[v].rpc);
    out.push_back(HashHex(text));
  }
  return out;
}

std::string ChangedViews(const std::vector<std::string>& images, const std::vector<std::string>& before,
                         const std::vector<std::string>& now) {
  std::string changed;
  for (std::size_t v = 0; v < images.size(); ++v) {
    if (v >= before.size() || v >= now.size() || before[v] != now[v]) {
      changed += (changed.empty() ? "" : ", ") + images[v];
    }
  }
  return changed;
}

std::string JobInputsKey(const std::vector<std::string>& fingerprints, int first, int second) {
  const auto at = [&](int v) {
    return v >= 0 && v < static_cast<int>(fingerprints.size()) ? fingerprints[static_cast<std::size_t>(v)]
                                                               : std::string("?");
  };
  return at(first) + at(second);
}

}  // namespace satstereo::internal
