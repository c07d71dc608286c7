// Multi-view label consistency on an analytic scene: a 20 x 20 px building, 10 m high, seen by four
// affine cameras (a nadir one and three tilted east or west), whose label images are rendered exactly.

#include "satstereo/mvs/label_consistency.h"

#include <gtest/gtest.h>

#include <cmath>

#include "satstereo/core/error.h"
#include "satstereo/geo/utm.h"
#include "test_support.h"

namespace satstereo {
namespace {

constexpr double kRoofM = 10.0;
// The footprint in ground pixels (the pixel grid at height 0, the same for every view).
constexpr int kC0 = 90, kC1 = 109, kR0 = 90, kR1 = 109;
constexpr int kSize = 200;

// col = ground column + shift_px_per_m * h, row = ground row: lon / lat on 100 px per 0.001 degree.
RpcModel AffineCamera(double shift_px_per_m) {
  RpcModel m;
  m.lon_off = 3.0;
  m.lat_off = 43.0;
  m.lon_scale = m.lat_scale = 0.001;
  m.height_scale = 100;
  m.samp_off = m.line_off = 100;
  m.samp_scale = m.line_scale = 100;
  m.samp.num[1] = 1.0;                                             // x
  m.samp.num[3] = shift_px_per_m * m.height_scale / m.samp_scale;  // z
  m.line.num[2] = -1.0;                                            // north up
  m.samp.den[0] = m.line.den[0] = 1.0;
  return m;
}

// The label each pixel sees: the building where the pixel's ray meets the roof or a wall (its ground
// column runs from col at height 0 to col - shift * H at the roof), else ground.
std::vector<std::uint8_t> RenderLabels(double shift_px_per_m) {
  std::vector<std::uint8_t> labels(kSize * kSize, 2);
  for (int row = kR0; row <= kR1; ++row) {
    for (int col = 0; col < kSize; ++col) {
      const double a = col, b = col - shift_px_per_m * kRoofM;
      // Ground pixel g covers [g - 0.5, g + 0.5).
      if (std::min(a, b) < kC1 + 0.5 && std::max(a, b) >= kC0 - 0.5) labels[row * kSize + col] = 6;
    }
  }
  return labels;
}

// The UTM position of ground pixel (col, row).
MapPoint GroundPoint(double col, double row, const UtmZone& zone) {
  return GeodeticToUtm(3.0 + (col - 100) / 100 * 0.001, 43.0 - (row - 100) / 100 * 0.001, zone);
}

class LabelConsistency : public ::testing::Test {
 protected:
  void SetUp() override {
    for (const double shift : {0.0, 0.5, -0.5, 0.3}) {
      cameras_.push_back(AffineCamera(shift));
      labels_.push_back(RenderLabels(shift));
    }
    // Each view's window starts at (10, 20) and runs to the image's end.
    for (std::size_t v = 0; v < cameras_.size(); ++v) {
      const ImageView<const std::uint8_t> full(labels_[v].data(), kSize, kSize);
      views_.push_back({&cameras_[v], full.Crop(10, 20, kSize - 10, kSize - 20), 10, 20});
    }
  }
  void Add(double col, double row, double h, std::uint8_t label) {
    const MapPoint p = GroundPoint(col, row, zone_);
    cloud_.Add(p.easting_m, p.northing_m, h, label, 0, 1, 0, 0);
  }

  UtmZone zone_ = UtmZoneFromEpsg(32631);
  std::vector<RpcModel> cameras_;
  std::vector<std::vector<std::uint8_t>> labels_;
  std::vector<LabelledView> views_;
  PointCloud cloud_ = [this] {
    PointCloud c;
    c.crs = zone_;
    return c;
  }();
};

TEST_F(LabelConsistency, DropsTheRoofPointsStandingBesideTheBuilding) {
  Add(100, 100, kRoofM, 6);      // the roof: building in every view
  Add(kC1 - 0.2, 100, 5.0, 6);   // the east wall half way up: the roof or the wall in every view
  Add(kC1 + 3, 100, kRoofM, 6);  // 3 px east of the roof at its height: a fattened wall pixel
  Add(kC1 + 3, 100, kRoofM, 2);  // the same as ground: not checked (fusion's ground filter)
  Add(kC0 - 7, 100, kRoofM, 6);  // 7 px west at roof height
  Add(100, 100, 0.0, 6);         // under the roof, labelled building: every view sees the roof there
  Add(5, 100, kRoofM, 6);        // inside one view's window only (the others' x < 10): not judged
  const LabelConsistencyOptions o = [] {
    LabelConsistencyOptions x;
    x.labels = {6};
    return x;
  }();
  const LabelConsistencySummary s = FilterByLabelConsistency(views_, o, &cloud_);
  // 3 px east: the nadir view and the two views that image heights eastwards look past the building
  // (1 of 4 agree); 7 px west: no view sees the building within a pixel (its widest wall image is 5 px).
  EXPECT_EQ(s.checked, 5);
  EXPECT_EQ(s.dropped, 2);
  ASSERT_EQ(cloud_.size(), 5u);
  const std::vector<double> heights(cloud_.height_m.begin(), cloud_.height_m.end());
  EXPECT_EQ(heights, (std::vector<double>{kRoofM, 5.0, kRoofM, 0.0, kRoofM}));
  EXPECT_EQ(cloud_.label, (std::vector<std::uint8_t>{6, 6, 2, 6, 6}));
}

TEST_F(LabelConsistency, KeepsWhatTooFewViewsSee) {
  Add(kC1 + 3, 100, kRoofM, 6);
  LabelConsistencyOptions o;
  o.labels = {6};
  o.min_views = 5;  // four views only
  EXPECT_EQ(FilterByLabelConsistency(views_, o, &cloud_).dropped, 0);
  o.min_views = 4;
  o.min_agreement = 0.25;  // the one view that sees the wall there agrees: 1 of 4 is enough
  EXPECT_EQ(FilterByLabelConsistency(views_, o, &cloud_).dropped, 0);
  o.min_agreement = 0.26;
  EXPECT_EQ(FilterByLabelConsistency(views_, o, &cloud_).dropped, 1);
  EXPECT_TRUE(cloud_.empty());
}

TEST_F(LabelConsistency, NoLabelsListedChecksNothing) {
  Add(kC1 + 3, 100, kRoofM, 6);
  const LabelConsistencySummary s = FilterByLabelConsistency(views_, LabelConsistencyOptions{}, &cloud_);
  EXPECT_EQ(s.checked, 0);
  EXPECT_EQ(cloud_.size(), 1u);
}

TEST_F(LabelConsistency, RefusesBadOptionsByName) {
  LabelConsistencyOptions o;
  o.labels = {6};
  o.min_agreement = 1.5;
  EXPECT_TRUE(test::CheckRefuses(o, "min_agreement"));
  o.min_agreement = 0.8;
  o.min_views = 0;
  EXPECT_TRUE(test::CheckRefuses(o, "min_views"));
  EXPECT_TRUE(test::ThrowsError([&] { FilterByLabelConsistency(views_, o, &cloud_); }, ErrorCategory::kInvalidInput));
  o.min_views = 2;
  views_[1].rpc = nullptr;
  EXPECT_THROW(FilterByLabelConsistency(views_, o, &cloud_), Error);
}

}  // namespace
}  // namespace satstereo

namespace satstereo {
namespace {

// Views 1 and 2 taken before the building stood (their labels all ground), views 0 and 3 after: with
// the dates, the roof point of a pair of later views is kept, and flagged change_only; without them,
// or when a view that disagrees is dated among those that agree, it is dropped.
TEST_F(LabelConsistency, KeepsAPointThatTheViewsBeforeAChangeContradict) {
  for (const std::size_t v : {std::size_t{1}, std::size_t{2}}) {
    std::fill(labels_[v].begin(), labels_[v].end(), std::uint8_t{2});
  }
  LabelConsistencyOptions o;
  o.labels = {6};
  const std::array<double, 2> pair_days = {420, 430};
  const auto check = [&](const std::array<double, 4>& days, const std::array<double, 2>* pair) {
    for (std::size_t v = 0; v < views_.size(); ++v) views_[v].day = days[v];
    cloud_ = PointCloud();
    cloud_.crs = zone_;
    Add(100, 100, kRoofM, 6);
    return FilterByLabelConsistency(views_, o, &cloud_, nullptr, pair);
  };
  const LabelConsistencySummary kept = check({400, 100, 110, 410}, &pair_days);
  EXPECT_EQ(kept.dropped, 0);
  EXPECT_EQ(kept.kept_for_change, 1);
  ASSERT_EQ(cloud_.size(), 1u);
  EXPECT_EQ(cloud_.change_only[0], 1);
  EXPECT_EQ(check({400, 100, 110, 410}, nullptr).dropped, 1);              // no dates: today's check
  EXPECT_EQ(check({400, 100, 405, 410}, &pair_days).dropped, 1);           // a disagreeing view among the agreeing
  EXPECT_EQ(check({400, 100, 110, std::nan("")}, &pair_days).dropped, 1);  // a view without a date
}

}  // namespace
}  // namespace satstereo
