// libFuzzer target: a job's point file (points.bin, read by `fuse` from a folder an engine wrote,
// perhaps cut short). Only satstereo::Error may leave, and a count past the file's size must not
// allocate it.

#include <cstddef>
#include <cstdint>

#include "fuzz_input_file.h"
#include "satstereo/core/error.h"
#include "satstereo/mvs/point_cloud_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace satstereo;
  static fuzz::InputFile file(".bin");
  try {
    ReadPointCloudFile(file.Write(data, size));
  } catch (const Error&) {
  }
  return 0;
}
