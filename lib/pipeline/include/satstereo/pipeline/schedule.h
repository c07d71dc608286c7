#pragma once

// Which of a plan's jobs or fusion tiles one worker takes: a list of ids and ranges ("0-5,9,12-"),
// or share `index` of `count` (the ids i with i % count == index, so that the shares of an array of
// batch tasks are even, whichever ids are slow). The engines (Slurm arrays, GNU Parallel, Dask) only
// hand out these numbers.

#include <string>
#include <vector>

namespace satstereo {

// Every id when `list` is empty. Throws Error(kInvalidInput) naming the text for a malformed list or
// an id outside [0, total).
std::vector<int> ParseIdList(const std::string& list, int total, const std::string& what = "id");

// Throws Error(kInvalidInput) unless 0 <= index < count.
std::vector<int> ShareOf(int index, int count, int total);

}  // namespace satstereo
