#include "satstereo/geo/crs.h"

#include <cmath>
#include <memory>

#include "proj_context.h"
#include "satstereo/core/error.h"

namespace satstereo {

using internal::PjDeleter;
using internal::ProjContext;

namespace {

std::string WktOf(ProjContext& context, PJ* crs, WktVersion version, const std::string& name) {
  const char* const one_line[] = {"MULTILINE=NO", nullptr};
  const char* wkt = version == WktVersion::kWkt1 ? proj_as_wkt(context.get(), crs, PJ_WKT1_GDAL, one_line)
                                                 : proj_as_wkt(context.get(), crs, PJ_WKT2_2019, nullptr);
  if (wkt == nullptr) throw Error(ErrorCategory::kInvalidInput, name + ": PROJ cannot write it as WKT");
  return wkt;
}

}  // namespace

std::string CrsWktFromEpsg(int epsg, WktVersion version) {
  ProjContext context;
  std::unique_ptr<PJ, PjDeleter> crs(
      proj_create_from_database(context.get(), "EPSG", std::to_string(epsg).c_str(), PJ_CATEGORY_CRS, 0, nullptr));
  if (!crs) {
    throw Error(ErrorCategory::kInvalidInput,
                "EPSG:" + std::to_string(epsg) + " is not a CRS in PROJ's database (" + context.LastError() + ")");
  }
  return WktOf(context, crs.get(), version, "EPSG:" + std::to_string(epsg));
}

std::string CrsWkt(const std::string& text, WktVersion version) {
  ProjContext context;
  std::unique_ptr<PJ, PjDeleter> crs(proj_create(context.get(), text.c_str()));
  if (!crs) throw Error(ErrorCategory::kInvalidInput, text + " is not a CRS PROJ knows (" + context.LastError() + ")");
  return WktOf(context, crs.get(), version, text);
}

std::string CrsWkt1WithEllipsoidalHeights(const std::string& horizontal_crs) {
  const std::string horizontal = CrsWkt(horizontal_crs, WktVersion::kWkt1);
  std::string name = horizontal_crs;
  if (const std::size_t open = horizontal.find("[\""); open != std::string::npos) {
    const std::size_t close = horizontal.find('"', open + 2);
    if (close != std::string::npos) name = horizontal.substr(open + 2, close - open - 2);
  }
  return "COMPD_CS[\"" + name + " + WGS 84 ellipsoidal height\"," + horizontal +
         ",VERT_CS[\"WGS 84 ellipsoidal height\",VERT_DATUM[\"Ellipsoid\",2002],UNIT[\"metre\",1,"
         "AUTHORITY[\"EPSG\",\"9001\"]],AXIS[\"Ellipsoidal height\",UP]]]";
}

struct CrsTransform::Impl {
  ProjContext context;
  std::unique_ptr<PJ, PjDeleter> operation;
  std::string description;
};

CrsTransform::CrsTransform(const std::string& source_crs, const std::string& target_crs)
    : impl_(std::make_unique<Impl>()) {
  impl_->description = source_crs.substr(0, 40) + " -> " + target_crs.substr(0, 40);
  std::unique_ptr<PJ, PjDeleter> raw(
      proj_create_crs_to_crs(impl_->context.get(), source_crs.c_str(), target_crs.c_str(), nullptr));
  if (!raw) {
    throw Error(ErrorCategory::kInvalidInput,
                "cannot transform " + impl_->description + ": " + impl_->context.LastError());
  }
  impl_->operation.reset(proj_normalize_for_visualization(impl_->context.get(), raw.get()));
  if (!impl_->operation) {
    throw Error(ErrorCategory::kInvalidInput,
                "cannot normalize the axis order of " + impl_->description + ": " + impl_->context.LastError());
  }
}

CrsTransform::~CrsTransform() = default;

namespace {
void Apply(PJ_CONTEXT* ctx, PJ* operation, PJ_DIRECTION direction, const std::string& description, double* x, double* y,
           double* z) {
  proj_errno_reset(operation);
  PJ_COORD c = proj_coord(*x, *y, z != nullptr ? *z : 0.0, HUGE_VAL);
  c = proj_trans(operation, direction, c);
  if (proj_errno(operation) != 0 || !std::isfinite(c.xyz.x) || !std::isfinite(c.xyz.y)) {
    const int e = proj_errno(operation);
    throw Error(ErrorCategory::kNumericalFailure,
                "cannot transform (" + std::to_string(*x) + ", " + std::to_string(*y) + ") with " + description +
                    (e != 0 ? std::string(": ") + proj_context_errno_string(ctx, e) : std::string()));
  }
  *x = c.xyz.x;
  *y = c.xyz.y;
  if (z != nullptr) *z = c.xyz.z;
}
}  // namespace

void CrsTransform::Forward(double* x, double* y, double* z) const {
  Apply(impl_->context.get(), impl_->operation.get(), PJ_FWD, impl_->description, x, y, z);
}

void CrsTransform::Inverse(double* x, double* y, double* z) const {
  Apply(impl_->context.get(), impl_->operation.get(), PJ_INV, impl_->description, x, y, z);
}

}  // namespace satstereo
