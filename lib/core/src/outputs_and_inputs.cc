#include "satstereo/core/outputs_and_inputs.h"

#include <filesystem>

#include "satstereo/core/error.h"

namespace satstereo {

namespace fs = std::filesystem;

bool SameFile(const std::string& a, const std::string& b) {
  std::error_code ec;
  if (fs::exists(a, ec) && fs::exists(b, ec)) return fs::equivalent(a, b, ec) && !ec;
  const fs::path ca = fs::weakly_canonical(fs::absolute(a, ec), ec);
  const fs::path cb = fs::weakly_canonical(fs::absolute(b, ec), ec);
  return !ec && ca == cb;
}

void CheckOutputsSpareInputs(const std::vector<std::string>& outputs, const std::vector<std::string>& inputs) {
  for (std::size_t k = 0; k < outputs.size(); ++k) {
    const std::string& out = outputs[k];
    if (out.empty()) continue;
    std::error_code ec;
    const bool exists = fs::exists(out, ec);  // an output not written yet is no input
    for (const std::string& in : inputs) {
      if (exists && !in.empty() && SameFile(in, out)) {
        throw Error(ErrorCategory::kInvalidInput,
                    out + ": is the input " + in + " (an output never replaces what the command reads)");
      }
    }
    for (std::size_t j = 0; j < k; ++j) {
      if (!outputs[j].empty() && SameFile(outputs[j], out)) {
        throw Error(ErrorCategory::kInvalidInput, out + " and " + outputs[j] + " are one file: give two outputs");
      }
    }
  }
}

}  // namespace satstereo
