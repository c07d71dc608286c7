#pragma once

// Dates as satellite metadata and pair selection use them: UTC days since 1970-01-01, fractional.

#include <optional>
#include <string>
#include <string_view>

namespace satstereo {

// UTC days since 1970-01-01 of a civil date and time (proleptic Gregorian). Throws
// Error(kInvalidInput) for a date the calendar does not have.
double DaysSinceEpoch(int year, int month, int day, int hour = 0, int minute = 0, double second = 0);
// The calendar month (1..12) of a DaysSinceEpoch value.
int MonthOfDays(double days);
// "YYYY-MM-DDThh:mm:ssZ" of a DaysSinceEpoch value (to the second).
std::string IsoDateTimeOfDays(double days);
// The DaysSinceEpoch value of "YYYY-MM-DDThh:mm:ss[.fff]Z" (IsoDateTimeOfDays's form); nullopt for
// any other text.
std::optional<double> DaysOfIsoDateTime(std::string_view text);
// LAS's adjusted standard GPS time of a UTC DaysSinceEpoch value: GPS seconds (since 1980-01-06,
// without UTC's leap seconds, 18 since 2017) minus 1e9.
double AdjustedStandardGpsTime(double utc_days);

}  // namespace satstereo
