#include "satstereo/rpc/rpc_validation.h"

#include <gtest/gtest.h>

#include <cmath>

#include "satstereo/io/rpc_io.h"
#include "test_support.h"

namespace satstereo {
namespace {

bool HasIssue(const RpcValidationReport& r, const std::string& check) {
  for (const auto& i : r.issues) {
    if (i.check == check && i.severity == RpcIssue::Severity::kError) return true;
  }
  return false;
}

TEST(RpcValidation, RealRpcsAreValid) {
  const char* const files[] = {"shareloc_pleiades_wv3/wv3_nitf/wv3_20.NTF", "s2p_pleiades/input_pair/img_01.tif",
                               "whu_tlc_dev/image/0/base0126block0066.rpc.vrt"};
  for (const char* relative : files) {
    SATSTEREO_DATA_OR_SKIP(path, relative);
    const RpcValidationReport r = ValidateRpc(ReadImageRpc(path));
    EXPECT_TRUE(r.ok()) << relative << ": " << r.BriefReport();
    EXPECT_EQ(r.localization_failures, 0);
    EXPECT_LT(r.max_round_trip_px, 1e-6);
    EXPECT_GT(r.localization_points, 300);
  }
}

TEST(RpcValidation, ReportsEveryKindOfDefect) {
  SATSTEREO_DATA_OR_SKIP(path, "s2p_pleiades/input_pair/img_01.tif");
  const RpcModel good = ReadImageRpc(path);

  RpcModel zero_scale = good;
  zero_scale.line_scale = 0.0;
  zero_scale.height_scale = std::nan("");
  const auto r1 = ValidateRpc(zero_scale);
  EXPECT_TRUE(HasIssue(r1, "scales"));
  EXPECT_EQ(r1.issues.size(), 2u) << r1.BriefReport();  // both reported, not only the first

  RpcModel nan_coefficient = good;
  nan_coefficient.samp.num[7] = std::numeric_limits<double>::infinity();
  const auto r2 = ValidateRpc(nan_coefficient);
  EXPECT_TRUE(HasIssue(r2, "coefficients"));
  EXPECT_NE(r2.BriefReport().find("SAMP_NUM_COEFF_8"), std::string::npos) << r2.BriefReport();

  RpcModel vanishing = good;
  vanishing.line.den = {};
  vanishing.line.den[0] = 0.1;
  vanishing.line.den[1] = 1.0;  // den = 0.1 + x vanishes at x = -0.1, inside [-1, 1]
  EXPECT_TRUE(HasIssue(ValidateRpc(vanishing), "denominator"));

  RpcModel folded = good;
  // A height term that reverses direction inside the volume: row gains -z + 2 z^3 (normalized).
  folded.line.num[3] = -1.0;
  folded.line.num[19] = 2.0;
  EXPECT_TRUE(HasIssue(ValidateRpc(folded), "height_monotonic")) << ValidateRpc(folded).BriefReport();

  RpcModel flat = good;
  flat.samp.num.fill(0.0);  // the column ignores the ground: nothing can be localized
  EXPECT_TRUE(HasIssue(ValidateRpc(flat), "localization"));
}

}  // namespace
}  // namespace satstereo
