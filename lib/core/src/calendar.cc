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

}  // namespace satstereo
