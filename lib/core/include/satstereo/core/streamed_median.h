#pragma once

// The exact median of finite floats that cannot be held: the values are streamed twice. The first
// pass counts the high 16 bits of each value's order-preserving key, which finds the bins holding the
// middle ranks; the second counts the low 16 bits of the values in those bins, which finds the middle
// values themselves. Memory: one count per distinct high half (at most 65536), then one per distinct
// low half in at most two bins; the heights of one water body fall in a few bins. Values come in
// batches, so that a histogram is allocated once per batch, not once per value.

#include <cstdint>
#include <span>
#include <utility>
#include <vector>

namespace satstereo {

class StreamedMedian {
 public:
  // First pass: a batch of values (finite), or all of another median's first pass.
  void Count(std::span<const float> values);
  void Merge(const StreamedMedian& other);
  // Second pass: every value counted, again, in batches of any size and order (the ones outside the
  // middle bins are only counted). The first call ends the first pass.
  void Refine(std::span<const float> values);

  std::int64_t size() const { return size_; }
  std::int64_t refined() const { return refined_; }  // values given to Refine()
  // MedianInPlace's value on the values (the middle one, or the mean of the two middle ones), to the
  // bit. Throws std::logic_error unless size() > 0 and refined() == size().
  double Median() const;

  using Histogram = std::vector<std::pair<std::uint16_t, std::int64_t>>;  // (half, count), by half

 private:
  void FindBins();

  std::int64_t size_ = 0, refined_ = 0;
  Histogram high_;
  bool bins_found_ = false;
  // For the ranks (size - 1) / 2 and size / 2: their bin, their rank inside it, and the low halves of
  // the bin's values (one histogram when both ranks share a bin).
  std::uint16_t bin_[2] = {0, 0};
  std::int64_t rank_in_bin_[2] = {0, 0};
  Histogram low_[2];
};

}  // namespace satstereo
