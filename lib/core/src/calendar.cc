#include "satstereo/core/calendar.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "satstereo/core/error.h"

namespace satstereo {

double DaysSinceEpoch(int year, int month, int day, int hour, int minute, double second) {
  using namespace std::chrono;
  const year_month_day date{std::chrono::year(year), std::chrono::month(static_cast<unsigned>(month)),
                            std::chrono::day(static_cast<unsigned>(day))};
  if (!date.ok()) {
    throw Error(ErrorCategory::kInvalidInput, "not a calendar date: " + std::to_string(year) + "-" +
                                                  std::to_string(month) + "-" + std::to_string(day));
  }
  const double days = static_cast<double>(sys_days(date).time_since_epoch().count());
  return days + (hour + (minute + second / 60.0) / 60.0) / 24.0;
}

int MonthOfDays(double days) {
  using namespace std::chrono;
  const year_month_day date{sys_days(std::chrono::days(static_cast<int>(std::floor(days))))};
  return static_cast<int>(static_cast<unsigned>(date.month()));
}

std::string IsoDateTimeOfDays(double days) {
  using namespace std::chrono;
  // Rounded to the second first, so that a time within half a second of midnight is the next day's
  // 00:00:00.
  const long long total = std::llround(days * 86400.0);
  const long long day = total >= 0 ? total / 86400 : -((-total + 86399) / 86400);
  const long long seconds = total - day * 86400;
  const year_month_day date{sys_days(std::chrono::days(day))};
  char text[64];
  std::snprintf(text, sizeof(text), "%04d-%02u-%02uT%02lld:%02lld:%02lldZ", static_cast<int>(date.year()),
                static_cast<unsigned>(date.month()), static_cast<unsigned>(date.day()), seconds / 3600,
                seconds % 3600 / 60, seconds % 60);
  return text;
}

std::optional<double> DaysOfIsoDateTime(std::string_view text) {
  int year = 0, month = 0, day = 0, hour = 0, minute = 0, consumed = 0;
  double second = 0;
  const std::string copy(text);
  if (std::sscanf(copy.c_str(), "%4d-%2d-%2dT%2d:%2d:%lfZ%n", &year, &month, &day, &hour, &minute, &second,
                  &consumed) != 6 ||
      consumed != static_cast<int>(copy.size())) {
    return std::nullopt;
  }
  try {
    return DaysSinceEpoch(year, month, day, hour, minute, second);
  } catch (const Error&) {
    return std::nullopt;
  }
}

double AdjustedStandardGpsTime(double utc_days) {
  // The UTC days (since 1970) from which GPS time is one more second ahead of UTC.
  static const double kLeaps[] = {DaysSinceEpoch(1981, 7, 1), DaysSinceEpoch(1982, 7, 1), DaysSinceEpoch(1983, 7, 1),
                                  DaysSinceEpoch(1985, 7, 1), DaysSinceEpoch(1988, 1, 1), DaysSinceEpoch(1990, 1, 1),
                                  DaysSinceEpoch(1991, 1, 1), DaysSinceEpoch(1992, 7, 1), DaysSinceEpoch(1993, 7, 1),
                                  DaysSinceEpoch(1994, 7, 1), DaysSinceEpoch(1996, 1, 1), DaysSinceEpoch(1997, 7, 1),
                                  DaysSinceEpoch(1999, 1, 1), DaysSinceEpoch(2006, 1, 1), DaysSinceEpoch(2009, 1, 1),
                                  DaysSinceEpoch(2012, 7, 1), DaysSinceEpoch(2015, 7, 1), DaysSinceEpoch(2017, 1, 1)};
  int leaps = 0;
  for (const double day : kLeaps) leaps += utc_days >= day;
  const double gps_epoch = DaysSinceEpoch(1980, 1, 6);
  return (utc_days - gps_epoch) * 86400.0 + leaps - 1e9;
}

}  // namespace satstereo
