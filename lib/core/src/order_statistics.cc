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
