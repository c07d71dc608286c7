// The synthetic generator's geometry against analytic cases: the pushbroom camera's projection and
// rays, the sun's position, the ENU -> UTM map, and ray casting on constructed scenes.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <numbers>

#include "satstereo/geo/local_enu_frame.h"
#include "satstereo/synth/ground_map.h"
#include "satstereo/synth/pushbroom_camera.h"
#include "satstereo/synth/render.h"
#include "satstereo/synth/scene.h"
#include "satstereo/synth/solar_position.h"
#include "satstereo/synth/visibility.h"

namespace satstereo {
namespace {

PushbroomCamera ObliqueCamera() {
  PushbroomCamera cam;
  const double th = 25 * std::numbers::pi / 180, ph = 0.7;
  const Eigen::Vector3d towards(std::sin(th) * std::sin(ph), std::sin(th) * std::cos(ph), std::cos(th));
  cam.position = 680e3 * towards;
  cam.velocity = Eigen::Vector3d(-1100, -7400, 0);
  const Eigen::Vector3d z = -towards;
  const Eigen::Vector3d y = (cam.velocity - cam.velocity.dot(z) * z).normalized();
  cam.rotation.col(0) = y.cross(z);
  cam.rotation.col(1) = y;
  cam.rotation.col(2) = z;
  cam.focal_px = 680e3 / 0.5;
  cam.col0 = 500;
  cam.row0 = 400;
  cam.line_rate_hz = 15000;
  return cam;
}

TEST(PushbroomCamera, RayPointsProjectBackToTheirPixel) {
  const PushbroomCamera cam = ObliqueCamera();
  double worst = 0;
  for (double col : {0.0, 123.4, 500.0, 999.5}) {
    for (double row : {-50.0, 0.0, 377.7, 800.0}) {
      Eigen::Vector3d o, d;
      cam.Ray(col, row, &o, &d);
      EXPECT_NEAR(d.norm(), 1.0, 1e-12);
      for (double s : {6.0e5, 7.5e5}) {
        const ImagePoint p = cam.Project(o + s * d);
        worst = std::max(worst, std::hypot(p.col - col, p.row - row));
      }
    }
  }
  EXPECT_LT(worst, 1e-6);
}

TEST(PushbroomCamera, RowsAreExposureTimesAndTheSensorPlaneHoldsTheRay) {
  const PushbroomCamera cam = ObliqueCamera();
  // A point in the sensor plane at time t lands on row row0 + t * line_rate.
  const double t = 0.013;
  const Eigen::Vector3d in_plane =
      cam.position + t * cam.velocity + 6.0e5 * cam.rotation.col(2) + 37.0 * cam.rotation.col(0);
  const ImagePoint p = cam.Project(in_plane);
  EXPECT_NEAR(p.row, cam.row0 + t * cam.line_rate_hz, 1e-9);
  EXPECT_NEAR(p.col, cam.col0 + cam.focal_px * 37.0 / 6.0e5, 1e-6);
}

TEST(SunPosition, OverheadAtTheSubsolarPointOfAnEquinoxAndASolstice) {
  // March equinox 2015-03-20 22:45 UTC: declination 0, the sun overhead on the equator at the
  // longitude of local solar noon; June solstice 2015-06-21 16:38 UTC: overhead at 23.44 N.
  struct Case {
    int month, day;
    double utc, lat_overhead;
  };
  for (const Case c : {Case{3, 20, 22.75, 0.0}, Case{6, 21, 16.633, 23.437}}) {
    double best = -90, best_lon = 0;
    for (double lon = -180; lon < 180; lon += 0.05) {
      const SunAngles s = SunPosition(2015, c.month, c.day, c.utc, lon, c.lat_overhead);
      if (s.elevation_deg > best) best = s.elevation_deg, best_lon = lon;
    }
    EXPECT_GT(best, 89.8) << "month " << c.month;
    // 45 degrees north of the subsolar point: elevation 45, the sun due south.
    const SunAngles north = SunPosition(2015, c.month, c.day, c.utc, best_lon, c.lat_overhead + 45);
    EXPECT_NEAR(north.elevation_deg, 45.0, 0.1);
    EXPECT_NEAR(north.azimuth_deg, 180.0, 0.2);
    // Six hours later (a quarter turn), the sun sets there on the equinox.
    if (c.month == 3) {
      EXPECT_NEAR(SunPosition(2015, 3, 21, 4.75, best_lon, 45).elevation_deg, 0.0, 0.5);
    }
  }
}

TEST(EnuToGridMap, CubicMatchesTheExactConversionToAMicrometre) {
  const LocalEnuFrame frame({-81.6557, 30.3322, -10});
  const UtmZone zone = UtmZoneOf(-81.6557, 30.3322);
  const EnuToGridMap map(frame, zone, Eigen::Vector3d(-900, -900, -30), Eigen::Vector3d(900, 900, 120));
  EXPECT_LT(map.max_error_m(), 1e-6);
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(-871, 333, 17), Eigen::Vector3d(512, -899, 111)}) {
    EXPECT_LT((map(p) - map.Exact(p)).norm(), 1e-6);
  }
}

// A flat scene with one flat-roofed box, seen by an oblique camera over its centre.
struct BoxScene {
  Scene scene = MakeFlatScene(-81.6557, 30.3322, 120, 120, 0.5, -10.0);
  LocalEnuFrame frame{{scene.center_lon_deg, scene.center_lat_deg, -10.0}};
  EnuToGridMap map{frame, scene.grid.zone, Eigen::Vector3d(-90, -90, -20), Eigen::Vector3d(90, 90, 40)};
  BoxScene() {
    Building b;
    b.footprint = Footprint{10, -5, 12, 8, 0.3};
    b.height_m = 15;
    AddBuilding(&scene, b);
  }
};

TEST(SceneRayCaster, HitsFlatGroundAndTheRoofAtTheirExactHeights) {
  const BoxScene s;
  const SceneRayCaster caster(s.scene, s.map);
  const double ground = -10.0, roof = -10.0 + 15.0;
  for (const double incidence : {3.0, 20.0, 38.0}) {
    const double th = incidence * std::numbers::pi / 180;
    const Eigen::Vector3d towards(std::sin(th) * 0.6, std::sin(th) * 0.8, std::cos(th));
    for (const Eigen::Vector3d& target : {Eigen::Vector3d(-40, 35, 0), Eigen::Vector3d(10, -5, 15)}) {
      // The ray through the ENU target from 600 km away.
      const Eigen::Vector3d origin = target + 6e5 * towards, direction = -towards;
      Eigen::Vector3d hit;
      ASSERT_TRUE(caster.Cast(origin, direction, &hit));
      const bool on_roof = target.z() > 0;
      EXPECT_NEAR(hit.z(), on_roof ? roof : ground, 1e-6) << incidence;
      // The hit is the grid point of the target itself (the target lies on the surface).
      const Eigen::Vector3d expected = s.map(target + Eigen::Vector3d(0, 0, 0));
      EXPECT_LT(std::hypot(hit.x() - expected.x(), hit.y() - expected.y()), 1e-3) << incidence;
    }
  }
}

TEST(SceneRayCaster, TheRoofOccludesTheGroundBehindIt) {
  const BoxScene s;
  const SceneRayCaster caster(s.scene, s.map);
  // From the roof centre straight up: nothing above. From the ground beside the box towards it: blocked.
  const double ci = s.scene.grid.ColumnOf(s.scene.center_e + 10), rj = s.scene.grid.RowOf(s.scene.center_n - 5);
  EXPECT_FALSE(caster.Occluded(ci, rj, s.scene.SurfaceAt(ci, rj) + 0.05, Eigen::Vector3d(0.1, 0.1, 1).normalized()));
  const double gi = s.scene.grid.ColumnOf(s.scene.center_e + 10 - 30);  // 30 m west of the box centre, on the ground
  EXPECT_TRUE(caster.Occluded(gi, rj, -10.0 + 0.05, Eigen::Vector3d(1, 0, 0.3).normalized()));    // low sun in the east
  EXPECT_FALSE(caster.Occluded(gi, rj, -10.0 + 0.05, Eigen::Vector3d(-1, 0, 0.3).normalized()));  // sun in the west
}

TEST(EnuToGridMap, InverseReturnsThePointTheCubicMapsThere) {
  const BoxScene s;
  for (const Eigen::Vector3d& enu :
       {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(-80, 75, 35), Eigen::Vector3d(60, -85, -15)}) {
    EXPECT_LT((s.map.Inverse(s.map(enu)) - enu).norm(), 1e-8);
  }
}

// A 20 x 20 m box 15 m tall at the centre of a flat 120 m scene.
Scene BoxOnFlatGround() {
  Scene scene = MakeFlatScene(-81.6557, 30.3322, 120, 120, 0.5, -10.0);
  Building b;
  b.footprint = Footprint{0, 0, 10, 10, 0};
  b.height_m = 15;
  AddBuilding(&scene, b);
  return scene;
}

EnuToGridMap MapOf(const Scene& scene) {
  const LocalEnuFrame frame{{scene.center_lon_deg, scene.center_lat_deg, -10.0}};
  return EnuToGridMap{frame, scene.grid.zone, Eigen::Vector3d(-90, -90, -20), Eigen::Vector3d(90, 90, 40)};
}

// The sun's cast shadows: a 15 m box lit from the east at 40 degrees shades a strip west of it
// 15 / tan 40 = 17.9 m wide; the renderer shades with the same map, so the image is dark there.
TEST(SunlitCells, ABoxShadesTheGroundBehindItForItsHeightOverTheTangentOfTheSunsElevation) {
  const Scene scene = BoxOnFlatGround();
  const EnuToGridMap map = MapOf(scene);
  const SunAngles sun{90, 40};
  const Image<std::uint8_t> lit = SunlitCells(scene, map, sun);
  const auto cell = [&](double x, double y) {
    return std::array<int, 2>{static_cast<int>(std::lround(scene.grid.ColumnOf(scene.center_e + x))),
                              static_cast<int>(std::lround(scene.grid.RowOf(scene.center_n + y)))};
  };
  const auto at = [&](double x, double y) { return static_cast<int>(lit(cell(x, y)[0], cell(x, y)[1])); };
  const double shadow = 15 / std::tan(40 * std::numbers::pi / 180);
  for (const double y : {-8.0, 0.0, 8.0}) {
    EXPECT_EQ(at(0, y), 1) << "roof";
    EXPECT_EQ(at(12, y), 1) << "east of the box, facing the sun";
    EXPECT_EQ(at(-10.8, y), 0) << "just west of the box";
    EXPECT_EQ(at(-10 - shadow + 0.8, y), 0) << "inside the shadow";
    EXPECT_EQ(at(-10 - shadow - 0.8, y), 1) << "past the shadow";
  }
  EXPECT_EQ(at(-20, 14), 1) << "north of the shadow";
  // The renderer's shadow map is this one, and the image is darker where it says shadow.
  PushbroomCamera camera = SatelliteCamera(0.5, 90, 188, 0.5);
  int width = 0, height = 0;
  FrameSquare(100, &camera, &width, &height);
  RenderOptions plain;
  plain.supersampling = 1;
  ViewConditions conditions;
  conditions.sun = sun;
  const RenderedView view = RenderView(scene, camera, map, width, height, conditions, plain);
  ASSERT_EQ(view.sunlit.width(), lit.width());
  std::int64_t differ = 0;
  for (int j = 0; j < lit.height(); ++j)
    for (int i = 0; i < lit.width(); ++i) differ += view.sunlit(i, j) != lit(i, j);
  EXPECT_EQ(differ, 0);
  double sum[2] = {0, 0};
  int count[2] = {0, 0};
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      if (!std::isfinite(view.east(x, y)) || view.height(x, y) > -9.5) continue;  // the ground only
      const int i = static_cast<int>(std::lround(scene.grid.ColumnOf(view.east(x, y))));
      const int j = static_cast<int>(std::lround(scene.grid.RowOf(view.north(x, y))));
      sum[lit(i, j)] += view.image(x, y);
      ++count[lit(i, j)];
    }
  }
  ASSERT_GT(count[0], 1000);
  ASSERT_GT(count[1], 10000);
  // Shaded ground gets the ambient fifth of the light: with the haze and the sensor's offset of 50 DN
  // about 137 against 263 DN on grass lit at 40 degrees (0.52; measured 141 against 270).
  EXPECT_LT(sum[0] / count[0], 0.6 * sum[1] / count[1]);
  EXPECT_GT(sum[0] / count[0], 0.45 * sum[1] / count[1]);
}

// A 20 x 20 m box 15 m tall, seen from 30 degrees off nadir with the satellite due east: the ground
// west of it is hidden for 15 tan 30 = 8.66 m, everything else is seen.
TEST(VisibleCells, ABoxHidesTheGroundBehindItForItsHeightTimesTheTangentOfTheIncidence) {
  const Scene scene = BoxOnFlatGround();
  const EnuToGridMap map = MapOf(scene);
  PushbroomCamera camera = SatelliteCamera(30, 90, 188, 0.5);
  int width = 0, height = 0;
  FrameSquare(100, &camera, &width, &height);
  const Image<std::uint8_t> visible = VisibleCells(scene, camera, map, width, height);
  const auto at = [&](double x, double y) {
    const int i = static_cast<int>(std::lround(scene.grid.ColumnOf(scene.center_e + x)));
    const int j = static_cast<int>(std::lround(scene.grid.RowOf(scene.center_n + y)));
    return static_cast<int>(visible(i, j));
  };
  const double shadow = 15 * std::tan(30 * std::numbers::pi / 180);
  for (const double y : {-8.0, 0.0, 8.0}) {
    EXPECT_EQ(at(0, y), 1) << "roof";
    EXPECT_EQ(at(12, y), 1) << "east of the box, facing the satellite";
    EXPECT_EQ(at(-10.8, y), 0) << "just west of the box";
    EXPECT_EQ(at(-10 - shadow + 0.8, y), 0) << "inside the hidden strip";
    EXPECT_EQ(at(-10 - shadow - 0.8, y), 1) << "past the hidden strip";
  }
  // Outside the image: the 100 m square framed, the scene's 120 m grid beyond it.
  EXPECT_EQ(at(-58, -58), 0);
  // Every cell a pixel's centre ray hits is one the view sees (the renderer's rays against the oracle).
  RenderOptions plain;
  plain.supersampling = 1;
  const RenderedView view = RenderView(scene, camera, map, width, height, ViewConditions{}, plain);
  std::int64_t hit = 0, hit_visible = 0;
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      if (!std::isfinite(view.east(x, y))) continue;
      ++hit;
      const int i = static_cast<int>(std::lround(scene.grid.ColumnOf(view.east(x, y))));
      const int j = static_cast<int>(std::lround(scene.grid.RowOf(view.north(x, y))));
      hit_visible += visible(i, j);
    }
  }
  ASSERT_GT(hit, 30000);
  // The misses are wall pixels: a ray that meets a wall rounds to the hidden cell at its foot.
  EXPECT_GT(static_cast<double>(hit_visible) / static_cast<double>(hit), 0.995);
}

TEST(Scene, RoofShapesHaveTheirProfiles) {
  Scene scene = MakeFlatScene(-81.6557, 30.3322, 100, 100, 0.5, 0.0);
  Building gabled;
  gabled.footprint = Footprint{-20, 0, 10, 6, 0};
  gabled.height_m = 6;
  gabled.roof = RoofShape::kGabled;
  gabled.roof_rise_m = 3;
  AddBuilding(&scene, gabled);
  Building court;
  court.footprint = Footprint{20, 0, 15, 12, 0};
  court.height_m = 9;
  court.roof = RoofShape::kCourtyard;
  court.courtyard_ring_m = 5;
  AddBuilding(&scene, court);
  auto at = [&](double x, double y) {
    return scene.SurfaceAt(scene.grid.ColumnOf(scene.center_e + x), scene.grid.RowOf(scene.center_n + y));
  };
  EXPECT_NEAR(at(-20, 0.25), 9.0 - 3.0 * 0.25 / 6, 1e-4);  // the ridge, a quarter metre off it
  EXPECT_NEAR(at(-20, 4.75), 6.0 + 3.0 * (1 - 4.75 / 6), 1e-4);
  EXPECT_NEAR(at(20, 0), 0.0, 1e-6);     // the court is open
  EXPECT_NEAR(at(20, 9.75), 9.0, 1e-6);  // the wing
  EXPECT_NEAR(at(0, 30), 0.0, 1e-6);
  const int ci = static_cast<int>(std::lround(scene.grid.ColumnOf(scene.center_e + 20)));
  const int cj = static_cast<int>(std::lround(scene.grid.RowOf(scene.center_n + 0)));
  EXPECT_EQ(scene.labels(ci, cj), us3d::kGround);
  EXPECT_EQ(scene.labels(ci, cj - 20), us3d::kBuilding);  // 10 m north: the wing
}

}  // namespace
}  // namespace satstereo
