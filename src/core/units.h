// Parsing of lengths with units as the CLI accepts them: "400mm", "40cm", "0.4m", "3" (mm).
#pragma once

#include <string>

namespace fabkit {

//! Parses a length and returns millimetres. Accepts a decimal number followed by mm, cm, m or in
//! (no unit means mm). Throws InputError naming `what` (e.g. "--size") on anything else,
//! on non-finite numbers and on values <= 0.
double parse_length_mm(const std::string& text, const std::string& what = "length");

//! Parses a stiffness and returns MPa: a number followed by Pa, kPa, MPa or GPa (no unit: MPa).
//! Throws InputError naming `what` on anything else, on non-finite values and on values <= 0.
double parse_modulus_mpa(const std::string& text, const std::string& what = "modulus");

}  // namespace fabkit
