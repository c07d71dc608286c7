#pragma once

// An output must never replace what a command reads: compared as files (device and inode, through any
// symlink or spelling of the path), not as names.

#include <string>
#include <vector>

namespace satstereo {

// Throws Error(kInvalidInput) naming both when an output is one of the inputs (an existing file that
// is the same file), or when two outputs are one file. Empty names are ignored.
void CheckOutputsSpareInputs(const std::vector<std::string>& outputs, const std::vector<std::string>& inputs);

// True when `a` and `b` name the same existing file, or the same path once made absolute with its
// symlinks resolved (for files not written yet).
bool SameFile(const std::string& a, const std::string& b);

}  // namespace satstereo
