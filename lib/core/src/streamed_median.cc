#include "satstereo/core/streamed_median.h"

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <tuple>

namespace satstereo {

namespace {

using Histogram = StreamedMedian::Histogram;

// Unsigned keys in the order of the floats: negative values reversed below the positive ones.
std::uint32_t KeyOf(float value) {
  std::uint32_t bits;
  std::memcpy(&bits, &value, sizeof(bits));
  return (bits & 0x80000000u) ? ~bits : (bits | 0x80000000u);
}

float ValueOf(std::uint32_t key) {
  const std::uint32_t bits = (key & 0x80000000u) ? (key & 0x7fffffffu) : ~key;
  float value;
  std::memcpy(&value, &bits, sizeof(value));
  return value;
}

// `into` plus `other`, both sorted by half.
void MergeInto(Histogram* into, const Histogram& other) {
  Histogram merged;
  merged.reserve(into->size() + other.size());
  auto a = into->cbegin();
  auto b = other.cbegin();
  while (a != into->cend() || b != other.end()) {
    if (b == other.end() || (a != into->cend() && a->first < b->first)) {
      merged.push_back(*a++);
    } else if (a == into->cend() || b->first < a->first) {
      merged.push_back(*b++);
    } else {
      merged.push_back({a->first, a->second + b->second});
      ++a;
      ++b;
    }
  }
  into->swap(merged);
}

// `into` plus the counts of `halves`, which it sorts.
void AddHalves(Histogram* into, std::vector<std::uint16_t>* halves) {
  if (halves->empty()) return;
  std::sort(halves->begin(), halves->end());
  Histogram runs;
  for (const std::uint16_t h : *halves) {
    if (runs.empty() || runs.back().first != h) runs.push_back({h, 0});
    ++runs.back().second;
  }
  MergeInto(into, runs);
}

// The half holding the rank-th value (0-based) of a histogram, and the rank inside it.
std::pair<std::uint16_t, std::int64_t> Locate(const Histogram& counts, std::int64_t rank) {
  for (const auto& [half, count] : counts) {
    if (rank < count) return {half, rank};
    rank -= count;
  }
  throw std::logic_error("StreamedMedian: a rank beyond the values counted");
}

}  // namespace

void StreamedMedian::Count(std::span<const float> values) {
  if (bins_found_) throw std::logic_error("StreamedMedian: Count() after Refine()");
  std::vector<std::uint16_t> halves(values.size());
  for (std::size_t i = 0; i < values.size(); ++i) halves[i] = static_cast<std::uint16_t>(KeyOf(values[i]) >> 16);
  AddHalves(&high_, &halves);
  size_ += static_cast<std::int64_t>(values.size());
}

void StreamedMedian::Merge(const StreamedMedian& other) {
  if (bins_found_ || other.bins_found_) throw std::logic_error("StreamedMedian: Merge() after Refine()");
  MergeInto(&high_, other.high_);
  size_ += other.size_;
}

void StreamedMedian::FindBins() {
  if (size_ > 0) {
    const std::int64_t ranks[2] = {(size_ - 1) / 2, size_ / 2};
    for (int i = 0; i < 2; ++i) std::tie(bin_[i], rank_in_bin_[i]) = Locate(high_, ranks[i]);
  }
  Histogram().swap(high_);
  bins_found_ = true;
}

void StreamedMedian::Refine(std::span<const float> values) {
  if (!bins_found_) FindBins();
  refined_ += static_cast<std::int64_t>(values.size());
  std::vector<std::uint16_t> halves[2];
  for (const float v : values) {
    const std::uint32_t key = KeyOf(v);
    const auto bin = static_cast<std::uint16_t>(key >> 16);
    if (bin == bin_[0]) {
      halves[0].push_back(static_cast<std::uint16_t>(key & 0xffffu));
    } else if (bin == bin_[1]) {
      halves[1].push_back(static_cast<std::uint16_t>(key & 0xffffu));
    }
  }
  AddHalves(&low_[0], &halves[0]);
  AddHalves(&low_[1], &halves[1]);
}

double StreamedMedian::Median() const {
  if (size_ == 0 || refined_ != size_) throw std::logic_error("StreamedMedian: Median() before both passes");
  float middle[2];
  for (int i = 0; i < 2; ++i) {
    const Histogram& lows = low_[bin_[i] == bin_[0] ? 0 : 1];
    middle[i] = ValueOf((std::uint32_t{bin_[i]} << 16) | Locate(lows, rank_in_bin_[i]).first);
  }
  if (size_ % 2) return middle[1];
  return 0.5 * (static_cast<double>(middle[0]) + middle[1]);
}

}  // namespace satstereo
