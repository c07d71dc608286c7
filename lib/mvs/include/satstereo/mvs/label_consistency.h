#pragma once

// Multi-view label consistency: a labelled point is checked against the label images of the other
// views. A roof point lies on the roof wherever it is seen from, and a wall's point lies against the
// wall, which the views from the other side see as the building too. A wall's pixel that took the
// roof's disparity (census fattening) gives a point at roof height standing in the air beside the
// building: the views from the other side, and the near-nadir ones, see the ground through it. Its
// label, taken from the reference view, is a building's, so the ground filter of fusion cannot tell;
// the other views can. On the 5-view city of the mvs tests, 79 % of the SGM building points that
// land on the ground more than 1 m off are dropped, 0.9 % of those within 1 m on a roof.
//
// A view agrees when one of the four pixels around the point's projection carries its label (the
// half pixel a label edge is uncertain by), so the views' RPCs must agree to about a pixel: each
// pair's pointing correction aligns only its own two views.

#include <array>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "satstereo/core/image.h"
#include "satstereo/core/schema.h"
#include "satstereo/mvs/point_cloud.h"
#include "satstereo/rpc/rpc_model.h"

namespace satstereo {

// A window of one view's label image: pixel (x, y) of `labels` is pixel (x0 + x, y0 + y) of the view,
// whose centre the RPC puts at (col, row) = (x0 + x, y0 + y).
struct LabelledView {
  const RpcModel* rpc = nullptr;
  ImageView<const std::uint8_t> labels;
  int x0 = 0, y0 = 0;
  double day = std::numeric_limits<double>::quiet_NaN();  // acquisition, UTC days since 1970 (NaN: unknown)
};

struct LabelConsistencyOptions {
  std::vector<std::uint8_t> labels;
  double min_agreement = 0.9;
  int min_views = 2;
  bool Check(std::string* why) const;

  // The buildings' points (US3D 6) checked: the pipeline's setting with label images.
  static LabelConsistencyOptions Buildings();

  template <typename Self, typename Visit>
  static void Fields(Self& o, Visit&& visit) {
    visit(Field{"labels", "", 0, 255,
                "the labels whose points are checked (ground is not: the ground beside a building is hidden from "
                "the views on its other side, and fusion filters it on its own); []: off"},
          o.labels);
    visit(Field{"min_agreement", "", 0, 1,
                "a point is dropped when fewer than this share of the views that see it have its label on one of "
                "the four pixels around its projection"},
          o.min_agreement);
    visit(Field{"min_views", "views", 1, kUnbounded,
                "points inside fewer views' windows are kept: too few witnesses to judge"},
          o.min_views);
  }
};

struct LabelConsistencySummary {
  std::int64_t checked = 0;  // points with a checked label and enough views
  std::int64_t dropped = 0;
  std::int64_t kept_for_change = 0;  // disagreements a change between the dates explains (pair_days)

  template <typename Self, typename Visit>
  static void Fields(Self& o, Visit&& visit) {
    visit(Field{"checked", "", 0, 0, "points with a checked label and enough views"}, o.checked);
    visit(Field{"dropped", "", 0, 0, "of those, the ones the other views' labels contradict"}, o.dropped);
    visit(Field{"kept_for_change", "", 0, 0,
                "of those, the ones kept because the views that contradict them are all earlier (or all later) "
                "than those that agree: the scene changed (with a fusion change policy)"},
          o.kept_for_change);
  }
};

// Drops the inconsistent points from `cloud` (the others keep their order). The views are the other
// views (never the one the labels came from). `kept` (optional): 1 for each point of the cloud as it
// came that stays, 0 for each dropped. With `pair_days` (the days of the cloud's own two views), a
// point is also kept when the scene changed between the dates: at least two views disagree, at least
// two agree (its own two among them), and every view that disagrees was taken before every view that
// agrees, or after (a building seen as bare ground by the views before it was built; fusion's
// change_policy then picks the state). Throws Error(kInvalidInput) for bad options or a view without
// an RPC.
LabelConsistencySummary FilterByLabelConsistency(const std::vector<LabelledView>& views,
                                                 const LabelConsistencyOptions& options, PointCloud* cloud,
                                                 std::vector<std::uint8_t>* kept = nullptr,
                                                 const std::array<double, 2>* pair_days = nullptr);

}  // namespace satstereo
