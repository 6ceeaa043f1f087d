#pragma once
/// @file
/// Calendar arithmetic for protocol timestamps (proleptic Gregorian calendar, UTC, no leap
/// seconds), so that parsers do not depend on the process's time zone (timegm, mktime).

#include <cstdint>

namespace sbnav::drivers::common {

struct CivilDate {
  int year = 1970;
  int month = 1;  ///< 1..12
  int day = 1;    ///< 1..31
};

bool leap_year(int year);
int days_in_month(int year, int month);
/// True for a real date of years 1..9999.
bool valid_date(int year, int month, int day);
/// Days since 1970-01-01 (negative before it). The date must be valid.
std::int64_t days_from_civil(const CivilDate& d);
/// Inverse of days_from_civil(), for years 1..9999.
CivilDate civil_from_days(std::int64_t days);

}  // namespace sbnav::drivers::common
