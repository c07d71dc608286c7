// The matchers: satstereo.match (census + SGM / MGM, every SgmOptions field a keyword argument), the
// WLS filter and OpenCV's StereoSGBM baseline, on NumPy images; disparity, confidence and summary.

#include <pybind11/stl.h>

#include <atomic>
#include <chrono>
#include <memory>
#include <string>

#include "bindings.h"
#include "satstereo/core/non_copyable.h"
#include "satstereo/io/options_json.h"
#include "satstereo/sgm/opencv_sgbm.h"
#include "satstereo/sgm/sgm.h"
#include "satstereo/sgm/wls_filter.h"

namespace satstereo::python {

namespace {

constexpr const char* kConventions =
    "Disparities follow x_right = x_left - d (Middlebury, KITTI, OpenCV), in pixels, float32, NaN = invalid.";

py::dict SummaryOf(const MatchSummary& s) {
  py::dict d = PyOf(RecordToJson(s)).cast<py::dict>();
  d["brief"] = s.BriefReport();
  return d;
}

py::dict ResultOf(DisparityMaps&& maps) {
  py::dict d;
  d["summary"] = SummaryOf(maps.summary);
  d["disparity"] = ArrayOf(std::move(maps.left));
  d["right_disparity"] = ArrayOf(std::move(maps.right));
  d["confidence"] = ArrayOf(std::move(maps.confidence));
  return d;
}

bool IsUint8(const py::handle& a) {
  return py::isinstance<py::array>(a) && py::reinterpret_borrow<py::array>(a).dtype().is(py::dtype::of<std::uint8_t>());
}

void CheckImages(const py::handle& left, const py::handle& right) {
  for (const py::handle& a : {left, right}) {
    if (!py::isinstance<py::array>(a)) {
      throw Error(ErrorCategory::kInvalidInput, "the images must be 2-D NumPy arrays of uint8 or uint16");
    }
    const py::dtype t = py::reinterpret_borrow<py::array>(a).dtype();
    if (!t.is(py::dtype::of<std::uint8_t>()) && !t.is(py::dtype::of<std::uint16_t>())) {
      throw Error(ErrorCategory::kInvalidInput,
                  "the images must be uint8 or uint16 (compared at their native depth), got " +
                      std::string(py::str(py::handle(t))));
    }
  }
  if (IsUint8(left) != IsUint8(right)) {
    throw Error(ErrorCategory::kInvalidInput, "the two images must have one dtype (uint8 or uint16)");
  }
}

// match(left, right) on views of the images' own depth (checked: uint8 or uint16, one dtype), as a dict.
template <typename F>
py::dict AtTheirDepth(const py::handle& left, const py::handle& right, F&& match) {
  CheckImages(left, right);
  if (IsUint8(left)) {
    const auto l = ImageOf<std::uint8_t>(left, "left"), r = ImageOf<std::uint8_t>(right, "right");
    return ResultOf(match(l.view, r.view));
  }
  const auto l = ImageOf<std::uint16_t>(left, "left"), r = ImageOf<std::uint16_t>(right, "right");
  return ResultOf(match(l.view, r.view));
}

std::optional<ArrayImage<std::uint8_t>> OptionalMask(const py::object& a, const char* what) {
  if (a.is_none()) return std::nullopt;
  return ImageOf<std::uint8_t>(a, what);
}

Image<float> CopyOf(ImageView<const float> v) {
  Image<float> out(v.width, v.height);
  for (int y = 0; y < v.height; ++y) std::copy(v.row(y), v.row(y) + v.width, out.row(y));
  return out;
}

// The matcher's workspace as Python holds it: one call at a time may use it (threads that share one
// got a SIGSEGV; now the second gets an InvalidInputError).
struct SharedWorkspace {
  MatchWorkspace workspace;
  std::atomic<bool> busy{false};
};

// Holds a workspace for one call, or throws when another call holds it.
class WorkspaceUse : NonCopyable {
 public:
  explicit WorkspaceUse(SharedWorkspace* shared) : shared_(shared) {
    if (shared_ && shared_->busy.exchange(true)) {
      shared_ = nullptr;
      throw Error(ErrorCategory::kInvalidInput,
                  "match: this MatchWorkspace is in use by another call (another thread): give each thread its own");
    }
  }
  ~WorkspaceUse() {
    if (shared_) shared_->busy = false;
  }
  MatchWorkspace* get() const { return shared_ ? &shared_->workspace : nullptr; }

 private:
  SharedWorkspace* shared_;
};

}  // namespace

void BindMatch(py::module_& m) {
  py::class_<SharedWorkspace, std::unique_ptr<SharedWorkspace>>(
      m, "MatchWorkspace",
      "Scratch memory of the matcher, kept across calls (it saves the allocation and the zeroing of fresh pages). "
      "One per thread: a call while another thread's call uses it raises InvalidInputError.")
      .def(py::init<>());

  m.def(
      "match",
      [](const py::handle& left, const py::handle& right, const py::object& left_valid, const py::object& right_valid,
         const py::object& labels, bool water_invalid, SharedWorkspace* workspace, const py::object& progress,
         const py::kwargs& options) {
        const SgmOptions o = OptionsFrom<SgmOptions>(options, "match");
        const auto lv = OptionalMask(left_valid, "left_valid"), rv = OptionalMask(right_valid, "right_valid");
        const auto lab = OptionalMask(labels, "labels");
        SemanticPrior prior;
        if (lab) {
          prior.labels = lab->view;
          prior.water_invalid = water_invalid;
        }
        PyProgress p(progress);
        const ImageView<const std::uint8_t> lvv = lv ? lv->view : ImageView<const std::uint8_t>();
        const ImageView<const std::uint8_t> rvv = rv ? rv->view : ImageView<const std::uint8_t>();
        const SemanticPrior* prior_ptr = lab ? &prior : nullptr;
        const WorkspaceUse use(workspace);
        return AtTheirDepth(left, right, [&](auto l, auto r) {
          return WithoutGil(&p, [&] { return MatchStereo(l, r, o, lvv, rvv, p.progress(), use.get(), prior_ptr); });
        });
      },
      py::arg("left"), py::arg("right"), py::kw_only(), py::arg("left_valid") = py::none(),
      py::arg("right_valid") = py::none(), py::arg("labels") = py::none(), py::arg("water_invalid") = true,
      py::arg("workspace") = nullptr, py::arg("progress") = py::none(),
      (std::string("Census + SGM / MGM stereo matching of two rectified images (2-D uint8 or uint16 arrays of one "
                   "size, compared at their native depth; not copied when their rows are contiguous).\n\n") +
       kConventions +
       "\n\nKeyword arguments: every SgmOptions field (satstereo.SgmOptions: min_disparity, max_disparity "
       "(inclusive), method (sgm or mgm), paths, p1, p2, subpixel, ...), with the C++ names and defaults; "
       "left_valid / right_valid: uint8 masks, non-zero = valid; labels: the left image's US3D labels as a "
       "matching prior (water invalid when water_invalid); workspace: a MatchWorkspace; progress: "
       "progress(fraction, message) -> False cancels (CancelledError). The GIL is released while matching.\n"
       "Returns a dict: disparity (float32), right_disparity, confidence (float32 in [0, 1]; 0 invalid, -1 "
       "filled) and summary (counts of each check, timings, the SIMD target).")
          .c_str());

  m.def(
      "wls",
      [](const py::handle& left_image, const py::dict& result, int min_disparity, int max_disparity,
         const py::object& left_valid, const py::kwargs& options) {
        const WlsOptions o = OptionsFrom<WlsOptions>(options, "wls");
        ArrayImage<std::uint16_t> guide = ImageOf<std::uint16_t>(left_image, "left_image");
        for (const char* key : {"disparity", "right_disparity"}) {
          if (!result.contains(key))
            throw Error(ErrorCategory::kInvalidInput, std::string("wls: the result has no ") + key);
        }
        DisparityMaps maps;
        maps.left = CopyOf(ImageOf<float>(result["disparity"], "disparity").view);
        maps.right = CopyOf(ImageOf<float>(result["right_disparity"], "right_disparity").view);
        if (result.contains("confidence") && !result["confidence"].is_none()) {
          maps.confidence = CopyOf(ImageOf<float>(result["confidence"], "confidence").view);
        }
        const auto lv = OptionalMask(py::reinterpret_borrow<py::object>(left_valid), "left_valid");
        const WlsSummary s = WithoutGil(nullptr, [&] {
          return ApplyWls(guide.view, min_disparity, max_disparity, o, &maps,
                          lv ? lv->view : ImageView<const std::uint8_t>());
        });
        py::dict d;
        d["disparity"] = ArrayOf(std::move(maps.left));
        d["confidence"] =
            maps.confidence.empty() ? py::object(py::none()) : py::object(ArrayOf(std::move(maps.confidence)));
        d["summary"] = PyOf(RecordToJson(s));
        return d;
      },
      py::arg("left_image"), py::arg("result"), py::arg("min_disparity"), py::arg("max_disparity"), py::kw_only(),
      py::arg("left_valid") = py::none(),
      (std::string("OpenCV ximgproc's weighted least squares filter of a match result (match's dict: disparity, "
                   "right_disparity, confidence; copied), guided by the left image (uint16; other dtypes converted), "
                   "over the result's range [min_disparity, max_disparity]. ") +
       kConventions + " Keyword arguments: WlsOptions' fields. Returns {disparity, confidence, summary}.")
          .c_str());

  m.def(
      "match_opencv",
      [](const py::handle& left, const py::handle& right, const py::kwargs& options) {
        const OpenCvSgbmOptions o = OptionsFrom<OpenCvSgbmOptions>(options, "match_opencv");
        return AtTheirDepth(
            left, right, [&](auto l, auto r) { return WithoutGil(nullptr, [&] { return MatchOpenCvSgbm(l, r, o); }); });
      },
      py::arg("left"), py::arg("right"),
      (std::string("OpenCV's StereoSGBM, the baseline, with the same conventions and result as match. ") +
       kConventions +
       " 16-bit images are scaled to 8 bits over their 0.5 % - 99.5 % range first. Keyword arguments: "
       "OpenCvSgbmOptions' fields.")
          .c_str());

  m.def(
      "_match_seconds_in_cpp",
      [](const py::handle& left, const py::handle& right, int repeats, const py::kwargs& options) {
        const SgmOptions o = OptionsFrom<SgmOptions>(options, "match");
        const auto l = ImageOf<std::uint16_t>(left, "left"), r = ImageOf<std::uint16_t>(right, "right");
        py::list seconds;
        for (int k = 0; k < repeats; ++k) {
          const auto start = std::chrono::steady_clock::now();
          WithoutGil(nullptr, [&] { return MatchStereo(l.view, r.view, o); });
          seconds.append(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
        }
        return seconds;
      },
      py::arg("left"), py::arg("right"), py::arg("repeats"),
      "Benchmark helper (benchmarks/python_bench.py): the wall seconds of `repeats` MatchStereo calls made from C++ "
      "on uint16 images, without the binding's conversions.");
}

}  // namespace satstereo::python
