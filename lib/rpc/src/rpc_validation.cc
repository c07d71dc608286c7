#include "satstereo/rpc/rpc_validation.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "satstereo/core/error.h"

namespace satstereo {

namespace {

std::string Format(const char* format, double a, double b = 0.0, double c = 0.0) {
  char buffer[256];
  std::snprintf(buffer, sizeof(buffer), format, a, b, c);
  return buffer;
}

double DenominatorAt(const RationalPolynomial& p, double x, double y, double z) {
  double m[20];
  RpcMonomials(x, y, z, m);
  double d = 0;
  for (int i = 0; i < 20; ++i) d += p.den[i] * m[i];
  return d;
}

}  // namespace

bool RpcValidationReport::ok() const {
  return std::none_of(issues.begin(), issues.end(),
                      [](const RpcIssue& i) { return i.severity == RpcIssue::Severity::kError; });
}

std::string RpcValidationReport::BriefReport() const {
  std::string out;
  for (const RpcIssue& issue : issues) {
    out += std::string(issue.severity == RpcIssue::Severity::kError ? "error" : "warning") + " [" + issue.check +
           "]: " + issue.message + "\n";
  }
  if (ok()) {
    out += Format("RPC OK: %.0f pixels localized, worst round trip %.2g px, min |denominator| %.3g\n",
                  localization_points, max_round_trip_px, min_abs_denominator);
  }
  return out;
}

namespace {

constexpr auto kError = RpcIssue::Severity::kError;
constexpr auto kWarning = RpcIssue::Severity::kWarning;
constexpr int kGrid = 11;  // samples per axis of the validity volume

void Add(RpcValidationReport* report, RpcIssue::Severity severity, const char* check, const std::string& message) {
  report->issues.push_back(RpcIssue{severity, check, message});
}

// Offsets and scales: finite, scales non-zero, a volume of less than a hemisphere with heights within
// 10 km of the ellipsoid.
void CheckScales(const RpcModel& rpc, RpcValidationReport* report) {
  for (const RpcNormalizationTerm& term : kRpcNormalization) {
    if (!term.is_scale) continue;
    const std::string name = term.name;
    const double value = rpc.*term.member;
    if (!std::isfinite(value) || value == 0.0) {
      Add(report, kError, "scales", name + " is " + std::to_string(value) + " (must be finite and non-zero)");
    } else if (value < 0.0) {
      Add(report, kWarning, "scales", name + " is negative (" + std::to_string(value) + ")");
    }
  }
  for (const RpcNormalizationTerm& term : kRpcNormalization) {
    if (!term.is_scale && !std::isfinite(rpc.*term.member)) {
      Add(report, kError, "scales", std::string(term.name) + " is not finite");
    }
  }
  const auto beyond = [&](double value, double limit, const char* name) {
    if (std::abs(value) > limit) {
      Add(report, kError, "scales",
          std::string(name) + " " + std::to_string(value) + " is beyond " + std::to_string(static_cast<int>(limit)));
    }
  };
  beyond(rpc.lat_off, 90.0, "LAT_OFF");
  beyond(rpc.lon_off, 180.0, "LONG_OFF");
  beyond(rpc.lat_scale, 90.0, "LAT_SCALE");
  beyond(rpc.lon_scale, 180.0, "LONG_SCALE");
  if (std::abs(rpc.height_off) > 1e4 || std::abs(rpc.height_scale) > 1e4) {
    Add(report, kError, "scales",
        "HEIGHT_OFF " + std::to_string(rpc.height_off) + " / HEIGHT_SCALE " + std::to_string(rpc.height_scale) +
            ": heights beyond 10 km");
  }
}

// False when a coefficient is not finite (each named).
bool CheckCoefficients(const RpcModel& rpc, RpcValidationReport* report) {
  const std::pair<const char*, const std::array<double, 20>*> polys[] = {{"LINE_NUM_COEFF", &rpc.line.num},
                                                                         {"LINE_DEN_COEFF", &rpc.line.den},
                                                                         {"SAMP_NUM_COEFF", &rpc.samp.num},
                                                                         {"SAMP_DEN_COEFF", &rpc.samp.den}};
  bool ok = true;
  for (const auto& [name, coefficients] : polys) {
    for (int i = 0; i < 20; ++i) {
      if (!std::isfinite((*coefficients)[i])) {
        Add(report, kError, "coefficients", std::string(name) + "_" + std::to_string(i + 1) + " is not finite");
        ok = false;
      }
    }
  }
  return ok;
}

// Denominators over the validity cube [-1, 1]^3 (normalized): no zero, no sign change. False when
// one vanishes.
bool CheckDenominators(const RpcModel& rpc, RpcValidationReport* report) {
  double min_abs = std::numeric_limits<double>::infinity();
  bool sign_change = false;
  for (const RationalPolynomial* p : {&rpc.line, &rpc.samp}) {
    const double reference = DenominatorAt(*p, 0, 0, 0);
    for (int i = 0; i < kGrid; ++i)
      for (int j = 0; j < kGrid; ++j)
        for (int k = 0; k < kGrid; ++k) {
          const double x = -1.0 + 2.0 * i / (kGrid - 1), y = -1.0 + 2.0 * j / (kGrid - 1),
                       z = -1.0 + 2.0 * k / (kGrid - 1);
          const double d = DenominatorAt(*p, x, y, z);
          min_abs = std::min(min_abs, std::abs(d));
          if (d * reference <= 0.0) sign_change = true;
        }
  }
  report->min_abs_denominator = min_abs;
  if (sign_change || min_abs < 1e-6) {
    Add(report, kError, "denominator",
        Format("a denominator vanishes inside the validity volume (min |den| %.3g)", min_abs));
    return false;
  }
  return true;
}

// Height response: along every vertical line of the ground grid, the image displacement between
// successive heights keeps its direction (positive dot product).
void CheckHeightResponse(const RpcModel& rpc, RpcValidationReport* report) {
  int non_monotonic = 0;
  for (int i = 0; i < kGrid; ++i) {
    for (int j = 0; j < kGrid; ++j) {
      const double lon = rpc.lon_off + rpc.lon_scale * (-1.0 + 2.0 * i / (kGrid - 1));
      const double lat = rpc.lat_off + rpc.lat_scale * (-1.0 + 2.0 * j / (kGrid - 1));
      ImagePoint previous = rpc.Project(lon, lat, rpc.height_off - rpc.height_scale);
      double dc0 = 0, dr0 = 0;
      for (int k = 1; k < kGrid; ++k) {
        const double h = rpc.height_off + rpc.height_scale * (-1.0 + 2.0 * k / (kGrid - 1));
        const ImagePoint p = rpc.Project(lon, lat, h);
        const double dc = p.col - previous.col, dr = p.row - previous.row;
        if (k > 1 && dc * dc0 + dr * dr0 <= 0.0) ++non_monotonic;
        dc0 = dc;
        dr0 = dr;
        previous = p;
      }
    }
  }
  if (non_monotonic > 0) {
    Add(report, kError, "height_monotonic",
        Format("the image position is not monotonic in height at %.0f of %.0f sampled ground positions", non_monotonic,
               kGrid * kGrid));
  }
}

// Localization over the image (offset +- scale) at the extreme and middle heights, and back.
void CheckLocalization(const RpcModel& rpc, RpcValidationReport* report) {
  for (int i = 0; i < kGrid; ++i) {
    for (int j = 0; j < kGrid; ++j) {
      for (int k = 0; k < 3; ++k) {
        const double col = rpc.samp_off + rpc.samp_scale * (-1.0 + 2.0 * i / (kGrid - 1));
        const double row = rpc.line_off + rpc.line_scale * (-1.0 + 2.0 * j / (kGrid - 1));
        const double h = rpc.height_off + rpc.height_scale * (k - 1.0);
        ++report->localization_points;
        try {
          double lon = 0, lat = 0;
          rpc.Localize(col, row, h, &lon, &lat);
          const ImagePoint back = rpc.Project(lon, lat, h);
          report->max_round_trip_px = std::max(report->max_round_trip_px, std::hypot(back.col - col, back.row - row));
        } catch (const Error&) {
          ++report->localization_failures;
        }
      }
    }
  }
  if (report->localization_failures > 0) {
    Add(report, kError, "localization",
        Format("localization did not converge for %.0f of %.0f pixels over the image and height range",
               report->localization_failures, report->localization_points));
  } else if (report->max_round_trip_px > 1e-6) {
    Add(report, kWarning, "localization", Format("localization round trip up to %.3g px", report->max_round_trip_px));
  }
}

}  // namespace

RpcValidationReport ValidateRpc(const RpcModel& rpc) {
  RpcValidationReport report;
  CheckScales(rpc, &report);
  const bool coefficients_ok = CheckCoefficients(rpc, &report);
  if (!report.ok() || !coefficients_ok) return report;  // the sampled checks need a usable model
  if (!CheckDenominators(rpc, &report)) return report;
  CheckHeightResponse(rpc, &report);
  CheckLocalization(rpc, &report);
  return report;
}

}  // namespace satstereo
