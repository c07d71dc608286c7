// One previous pixel's term of the SGM recursion over a vector of disparity lanes, shared by the
// full-volume and the range path kernels (sgm_kernels.cc, range_kernels.cc). A Highway per-target
// header: each target's pass of foreach_target.h includes it again.

#if defined(SATSTEREO_SGM_PATH_TERM_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef SATSTEREO_SGM_PATH_TERM_INL_H_
#undef SATSTEREO_SGM_PATH_TERM_INL_H_
#else
#define SATSTEREO_SGM_PATH_TERM_INL_H_
#endif

#include <hwy/highway.h>

#include <cstdint>

HWY_BEFORE_NAMESPACE();
namespace satstereo::sgm_kernels::HWY_NAMESPACE {

// min(L(d), L(d - 1) + P1, L(d + 1) + P1, min L + P2) - min L for the lanes of `d` from l + j, where
// `ljump` is min L + P2 and `lmin` min L (lanes j - 1 and j + Lanes(d) are read: guards or neighbours).
template <class D>
HWY_INLINE hwy::HWY_NAMESPACE::Vec<D> PathTerm(D d, const std::uint8_t* l, int j, hwy::HWY_NAMESPACE::Vec<D> p1,
                                               hwy::HWY_NAMESPACE::Vec<D> lmin, hwy::HWY_NAMESPACE::Vec<D> ljump) {
  namespace hn = hwy::HWY_NAMESPACE;
  const auto same = hn::LoadU(d, l + j);
  const auto below = hn::SaturatedAdd(hn::LoadU(d, l + j - 1), p1);
  const auto above = hn::SaturatedAdd(hn::LoadU(d, l + j + 1), p1);
  return hn::Sub(hn::Min(hn::Min(same, ljump), hn::Min(below, above)), lmin);
}

}  // namespace satstereo::sgm_kernels::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#endif  // SATSTEREO_SGM_PATH_TERM_INL_H_
