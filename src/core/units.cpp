#include "core/units.h"

#include <charconv>
#include <cmath>
#include <initializer_list>

#include "core/error.h"

namespace fabkit {

namespace {

struct Unit {
  const char* name;
  double scale;
};

// "<number><unit>" with the unit from `units` (the first entry is the default, written "").
double parse_with_unit(const std::string& text, const std::string& what, const char* kind, const char* example,
                       std::initializer_list<Unit> units) {
  const char* begin = text.data();
  const char* end = text.data() + text.size();
  double value = 0.0;
  const auto [ptr, ec] = std::from_chars(begin, end, value);
  if (ec != std::errc() || ptr == begin)
    throw InputError(what + ": '" + text + "' is not a " + kind + " (expected e.g. " + example + ")");
  const std::string unit(ptr, end);
  double scale = 0.0;
  std::string names;
  for (const Unit& u : units) {
    if (unit == u.name) scale = u.scale;
    if (*u.name) names += names.empty() ? u.name : std::string(", ") + u.name;
  }
  if (scale == 0.0)
    throw InputError(what + ": unknown unit '" + unit + "' in '" + text + "' (use " + names + ")");
  const double result = value * scale;
  if (!std::isfinite(result) || result <= 0.0)
    throw InputError(what + ": '" + text + "' must be a positive finite " + kind);
  return result;
}

}  // namespace

double parse_length_mm(const std::string& text, const std::string& what) {
  return parse_with_unit(text, what, "length", "400mm, 40cm, 0.4m",
                         {{"", 1.0}, {"mm", 1.0}, {"cm", 10.0}, {"m", 1000.0}, {"in", 25.4}});
}

double parse_modulus_mpa(const std::string& text, const std::string& what) {
  return parse_with_unit(text, what, "modulus", "200MPa, 0.2GPa",
                         {{"", 1.0}, {"Pa", 1e-6}, {"kPa", 1e-3}, {"MPa", 1.0}, {"GPa", 1e3}});
}

}  // namespace fabkit
