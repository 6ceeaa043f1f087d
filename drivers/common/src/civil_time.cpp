#include "sbnav/drivers/common/civil_time.hpp"

namespace sbnav::drivers::common {

namespace {

// Floor division for the leap-year counts of years before 1970.
std::int64_t floor_div(std::int64_t a, std::int64_t b) {
  const std::int64_t q = a / b;
  return (a % b != 0 && (a < 0) != (b < 0)) ? q - 1 : q;
}

// Leap years in [1, year].
std::int64_t leaps_through(std::int64_t year) {
  return floor_div(year, 4) - floor_div(year, 100) + floor_div(year, 400);
}

constexpr int kDaysBeforeMonth[12] = {0, 31, 59, 90, 120, 151, 181, 212, 243, 273, 304, 334};

}  // namespace

bool leap_year(int year) { return (year % 4 == 0 && year % 100 != 0) || year % 400 == 0; }

int days_in_month(int year, int month) {
  constexpr int kDays[12] = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  if (month < 1 || month > 12) return 0;
  return kDays[month - 1] + ((month == 2 && leap_year(year)) ? 1 : 0);
}

bool valid_date(int year, int month, int day) {
  return year >= 1 && year <= 9999 && month >= 1 && month <= 12 && day >= 1 &&
         day <= days_in_month(year, month);
}

std::int64_t days_from_civil(const CivilDate& d) {
  const std::int64_t y = d.year;
  std::int64_t days = 365 * (y - 1970) + (leaps_through(y - 1) - leaps_through(1969));
  days += kDaysBeforeMonth[d.month - 1] + ((d.month > 2 && leap_year(d.year)) ? 1 : 0);
  return days + d.day - 1;
}

CivilDate civil_from_days(std::int64_t days) {
  // A year estimate within one of the truth, then corrected.
  CivilDate d;
  std::int64_t y = 1970 + floor_div(days * 400, 146097);
  if (y < 1) y = 1;
  if (y > 9999) y = 9999;
  d.year = static_cast<int>(y);
  while (d.year > 1 && days_from_civil({d.year, 1, 1}) > days) --d.year;
  while (d.year < 9999 && days_from_civil({d.year + 1, 1, 1}) <= days) ++d.year;
  std::int64_t left = days - days_from_civil({d.year, 1, 1});
  d.month = 1;
  while (d.month < 12 && left >= days_in_month(d.year, d.month)) {
    left -= days_in_month(d.year, d.month);
    ++d.month;
  }
  d.day = static_cast<int>(left) + 1;
  return d;
}

}  // namespace sbnav::drivers::common
