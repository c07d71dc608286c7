#pragma once

// Medians and quantiles of samples in linear time (std::nth_element), in double.

#include <vector>

namespace satstereo {

// The median of values (the middle one, or the mean of the two middle ones), which it reorders;
// `values` must not be empty.
double MedianInPlace(std::vector<float>* values);

// MedianInPlace's value for values already sorted ascending, without touching them.
double MedianOfSorted(const std::vector<float>& sorted);

// MedianInPlace of the deviations static_cast<float>(|v - centre|) of sorted values, to the bit, in
// one walk outward from `centre` (the deviations of sorted values fall, then rise); `sorted` must not
// be empty.
double MedianDeviationOfSorted(const std::vector<float>& sorted, double centre);

// The q-quantile (q in [0, 1]) of values, linear between the order statistics around q (n - 1) (type
// 7 of Hyndman & Fan), which it reorders; `values` must not be empty.
double QuantileInPlace(std::vector<float>* values, double q);

// The element at n / 2 (of an even count, the upper of the two middle ones), which it reorders; NaN
// for no values. The DSM registration and scores use it on their differences.
double UpperMedianInPlace(std::vector<double>* values);

}  // namespace satstereo
