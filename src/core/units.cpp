#include "core/units.h"

#include <charconv>
#include <cmath>

#include "core/error.h"

namespace fabkit {

double parse_length_mm(const std::string& text, const std::string& what) {
  const char* begin = text.data();
  const char* end = text.data() + text.size();
  double value = 0.0;
  const auto [ptr, ec] = std::from_chars(begin, end, value);
  if (ec != std::errc() || ptr == begin)
    throw InputError(what + ": '" + text + "' is not a length (expected e.g. 400mm, 40cm, 0.4m)");
  const std::string unit(ptr, end);
  double scale = 0.0;
  if (unit.empty() || unit == "mm") scale = 1.0;
  else if (unit == "cm") scale = 10.0;
  else if (unit == "m") scale = 1000.0;
  else if (unit == "in") scale = 25.4;
  else
    throw InputError(what + ": unknown unit '" + unit + "' in '" + text + "' (use mm, cm, m or in)");
  const double mm = value * scale;
  if (!std::isfinite(mm) || mm <= 0.0)
    throw InputError(what + ": '" + text + "' must be a positive finite length");
  return mm;
}

}  // namespace fabkit
