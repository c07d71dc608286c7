// Matches a rectified pair with the library and scores it against a ground-truth disparity map:
//   match_pair LEFT RIGHT GROUND_TRUTH DMIN DMAX
// It prints the matcher's summary and the stereo metrics (EPE, D1), as a user's program would.

#include <cstdio>
#include <cstdlib>
#include <limits>
#include <string>

#include "satstereo/core/error.h"
#include "satstereo/eval/stereo_metrics.h"
#include "satstereo/io/raster_dataset.h"
#include "satstereo/sgm/sgm.h"

int main(int argc, char** argv) {
  using namespace satstereo;
  if (argc != 6) {
    std::fprintf(stderr, "usage: %s LEFT RIGHT GROUND_TRUTH DMIN DMAX\n", argv[0]);
    return 2;
  }
  try {
    const Image<std::uint8_t> left = RasterDataset(argv[1]).Read<std::uint8_t>(1);
    const Image<std::uint8_t> right = RasterDataset(argv[2]).Read<std::uint8_t>(1);
    Image<float> truth = RasterDataset(argv[3]).Read<float>(1);
    for (int y = 0; y < truth.height(); ++y) {
      for (int x = 0; x < truth.width(); ++x) {
        if (truth(x, y) <= 0) truth(x, y) = std::numeric_limits<float>::quiet_NaN();  // Middlebury: 0 unknown
      }
    }
    SgmOptions options;
    options.min_disparity = std::atoi(argv[4]);
    options.max_disparity = std::atoi(argv[5]);
    const DisparityMaps maps = MatchStereo(left.view(), right.view(), options);
    const StereoMetrics m = EvaluateStereo(maps.left.view(), truth.view());
    std::printf("%s\n", maps.summary.BriefReport().c_str());
    std::printf("match_pair ok: EPE %.3f px, D1 %.4f, %lld pixels scored\n", m.epe_px, m.d1,
                static_cast<long long>(m.evaluated_pixels));
    return 0;
  } catch (const Error& e) {
    std::fprintf(stderr, "match_pair: %s\n", e.what());
    return ExitCodeFor(e.category());
  }
}
