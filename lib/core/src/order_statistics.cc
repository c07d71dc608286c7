#include "satstereo/core/order_statistics.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>

namespace satstereo {

double MedianInPlace(std::vector<float>* values) {
  std::vector<float>& v = *values;
  const auto middle = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), middle, v.end());
  if (v.size() % 2) return *middle;
  return 0.5 * (static_cast<double>(*std::max_element(v.begin(), middle)) + *middle);
}

double MedianOfSorted(const std::vector<float>& v) {
  const std::size_t n = v.size();
  if (n % 2) return v[n / 2];
  return 0.5 * (static_cast<double>(v[n / 2 - 1]) + v[n / 2]);
}

double MedianDeviationOfSorted(const std::vector<float>& v, double centre) {
  const std::size_t n = v.size();
  const auto deviation = [&](std::size_t i) { return static_cast<float>(std::abs(v[i] - centre)); };
  // Two runs of non-decreasing deviations, merged: left from the first value below the centre going
  // down, right from the first one at or above it going up. Order statistics n / 2 - 1 and n / 2.
  std::size_t right = static_cast<std::size_t>(std::lower_bound(v.begin(), v.end(), centre) - v.begin());
  std::size_t left = right;  // one past the next left index
  float previous = 0, current = 0;
  for (std::size_t k = 0; k <= n / 2; ++k) {
    previous = current;
    const bool take_left = left > 0 && (right >= n || deviation(left - 1) <= deviation(right));
    current = take_left ? deviation(--left) : deviation(right++);
  }
  if (n % 2) return current;
  return 0.5 * (static_cast<double>(previous) + current);
}

double QuantileInPlace(std::vector<float>* values, double q) {
  std::vector<float>& v = *values;
  const double position = q * static_cast<double>(v.size() - 1);
  const auto below = static_cast<std::ptrdiff_t>(std::floor(position));
  std::nth_element(v.begin(), v.begin() + below, v.end());
  const double low = v[static_cast<std::size_t>(below)], fraction = position - static_cast<double>(below);
  if (fraction == 0) return low;
  const double high = *std::min_element(v.begin() + below + 1, v.end());
  return low + fraction * (high - low);
}

double UpperMedianInPlace(std::vector<double>* values) {
  if (values->empty()) return std::numeric_limits<double>::quiet_NaN();
  const auto middle = values->begin() + static_cast<std::ptrdiff_t>(values->size() / 2);
  std::nth_element(values->begin(), middle, values->end());
  return *middle;
}

}  // namespace satstereo
