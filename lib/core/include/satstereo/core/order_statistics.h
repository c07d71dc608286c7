#pragma once

// Medians and quantiles of samples in linear time (std::nth_element), in double.

#include <vector>

namespace satstereo {

// The median of values (the middle one, or the mean of the two middle ones), which it reorders;
// `values` must not be empty.
double MedianInPlace(std::vector<float>* values);

// The q-quantile (q in [0, 1]) of values, linear between the order statistics around q (n - 1) (type
// 7 of Hyndman & Fan), which it reorders; `values` must not be empty.
double QuantileInPlace(std::vector<float>* values, double q);

// The element at n / 2 (of an even count, the upper of the two middle ones), which it reorders; NaN
// for no values. The DSM registration and scores use it on their differences.
double UpperMedianInPlace(std::vector<double>* values);

}  // namespace satstereo
