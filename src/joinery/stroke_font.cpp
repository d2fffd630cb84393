#include "joinery/stroke_font.h"

#include <array>
#include <charconv>
#include <cmath>
#include <string>

#include "core/error.h"

namespace fabkit::joinery {

namespace {

constexpr double kGridWidth = 4.0;   // glyph grid units across a cell
constexpr double kGridHeight = 6.0;  // grid units of the cap height

// Glyphs on the 4 × 6 grid, y up, baseline y = 0: strokes separated by '|', points by ' '.
// Drawn for this project. Round letters use 45° chamfers instead of arcs: they engrave cleanly at
// label sizes (3–10 mm) and keep the vertex count low.
struct GlyphSource {
  char c;
  const char* strokes;
};
constexpr GlyphSource kGlyphs[] = {
    {'0', "1,0 0,1 0,5 1,6 3,6 4,5 4,1 3,0 1,0|1,1.5 3,4.5"},
    {'1', "1,5 2,6 2,0|1,0 3,0"},
    {'2', "0,5 1,6 3,6 4,5 4,4 0,0 4,0"},
    {'3', "0,5 1,6 3,6 4,5 4,4 3,3 4,2 4,1 3,0 1,0 0,1|1.5,3 3,3"},
    {'4', "3,0 3,6 0,2 4,2"},
    {'5', "4,6 0,6 0,3.5 3,3.5 4,2.5 4,1 3,0 1,0 0,1"},
    {'6', "4,5 3,6 1,6 0,5 0,1 1,0 3,0 4,1 4,2.5 3,3.5 1,3.5 0,2.5"},
    {'7', "0,6 4,6 4,5 1.5,0"},
    {'8', "1,3 0,4 0,5 1,6 3,6 4,5 4,4 3,3 1,3 0,2 0,1 1,0 3,0 4,1 4,2 3,3"},
    {'9', "0,1 1,0 3,0 4,1 4,5 3,6 1,6 0,5 0,3.5 1,2.5 3,2.5 4,3.5"},
    {'A', "0,0 2,6 4,0|0.6667,2 3.3333,2"},
    {'B', "0,3 3,3 4,4 4,5 3,6 0,6 0,0 3,0 4,1 4,2 3,3"},
    {'C', "4,5 3,6 1,6 0,5 0,1 1,0 3,0 4,1"},
    {'D', "0,0 0,6 2,6 4,4 4,2 2,0 0,0"},
    {'E', "4,6 0,6 0,0 4,0|0,3 3,3"},
    {'F', "4,6 0,6 0,0|0,3 3,3"},
    {'G', "4,5 3,6 1,6 0,5 0,1 1,0 3,0 4,1 4,3 2,3"},
    {'H', "0,0 0,6|4,0 4,6|0,3 4,3"},
    {'I', "1,6 3,6|2,6 2,0|1,0 3,0"},
    {'J', "4,6 4,1 3,0 1,0 0,1"},
    {'K', "0,0 0,6|4,6 0,2|1.5,3.5 4,0"},
    {'L', "0,6 0,0 4,0"},
    {'M', "0,0 0,6 2,3 4,6 4,0"},
    {'N', "0,0 0,6 4,0 4,6"},
    {'O', "1,0 0,1 0,5 1,6 3,6 4,5 4,1 3,0 1,0"},
    {'P', "0,0 0,6 3,6 4,5 4,4 3,3 0,3"},
    {'Q', "1,0 0,1 0,5 1,6 3,6 4,5 4,1 3,0 1,0|2.5,1.5 4,0"},
    {'R', "0,0 0,6 3,6 4,5 4,4 3,3 0,3|2,3 4,0"},
    {'S', "4,5 3,6 1,6 0,5 0,4 1,3 3,3 4,2 4,1 3,0 1,0 0,1"},
    {'T', "0,6 4,6|2,6 2,0"},
    {'U', "0,6 0,1 1,0 3,0 4,1 4,6"},
    {'V', "0,6 2,0 4,6"},
    {'W', "0,6 1,0 2,4 3,0 4,6"},
    {'X', "0,0 4,6|0,6 4,0"},
    {'Y', "0,6 2,3 4,6|2,3 2,0"},
    {'Z', "0,6 4,6 0,0 4,0"},
    {'-', "1,3 3,3"},
    {'#', "1.5,0.5 1.5,5.5|2.5,0.5 2.5,5.5|0.5,2 3.5,2|0.5,4 3.5,4"},
    // Dots are small closed squares: a zero-length stroke is dropped by some laser software.
    {'.', "1.75,0 2.25,0 2.25,0.5 1.75,0.5 1.75,0"},
    {':', "1.75,0.5 2.25,0.5 2.25,1 1.75,1 1.75,0.5|1.75,4 2.25,4 2.25,4.5 1.75,4.5 1.75,4"},
    {'/', "0,0 4,6"},
    {' ', ""},
};

using GlyphStrokes = std::vector<Polyline2>;  // grid units

struct Font {
  std::array<bool, 128> known{};
  std::array<GlyphStrokes, 128> glyphs;
};

double parse_number(std::string_view s) {
  double v = 0.0;
  const auto res = std::from_chars(s.data(), s.data() + s.size(), v);
  FABKIT_ASSERT(res.ec == std::errc() && res.ptr == s.data() + s.size(),
                "bad glyph number '" + std::string(s) + "'");
  return v;
}

GlyphStrokes parse_glyph(std::string_view src) {
  GlyphStrokes strokes;
  if (src.empty()) return strokes;
  strokes.emplace_back();
  size_t i = 0;
  while (i < src.size()) {
    if (src[i] == '|') {
      strokes.emplace_back();
      ++i;
      continue;
    }
    if (src[i] == ' ') {
      ++i;
      continue;
    }
    size_t j = i;
    while (j < src.size() && src[j] != ' ' && src[j] != '|') ++j;
    const std::string_view point = src.substr(i, j - i);
    const size_t comma = point.find(',');
    FABKIT_ASSERT(comma != std::string_view::npos, "glyph point without comma");
    strokes.back().emplace_back(parse_number(point.substr(0, comma)), parse_number(point.substr(comma + 1)));
    i = j;
  }
  return strokes;
}

// Parsed once; read-only afterwards (function-local static: thread-safe initialisation).
const Font& font() {
  static const Font kFont = [] {
    Font f;
    for (const GlyphSource& g : kGlyphs) {
      const auto c = static_cast<unsigned char>(g.c);
      f.known[c] = true;
      f.glyphs[c] = parse_glyph(g.strokes);
    }
    return f;
  }();
  return kFont;
}

void check_text(std::string_view text, double height_mm) {
  if (!std::isfinite(height_mm) || height_mm <= 0.0)
    throw InputError("stroke_text: text height " + std::to_string(height_mm) + " mm must be positive");
  const Font& f = font();
  for (size_t k = 0; k < text.size(); ++k) {
    const auto c = static_cast<unsigned char>(text[k]);
    if (c >= 128 || !f.known[c]) {
      const std::string shown =
          c >= 32 && c < 127 ? "'" + std::string(1, text[k]) + "'" : "byte " + std::to_string(int(c));
      throw InputError("stroke_text: \"" + std::string(text) + "\": character " + shown + " at position " +
                       std::to_string(k + 1) + " is not in the stroke font (supported: " +
                       std::string(kStrokeFontCharacters) + " upper case only)");
    }
  }
}

}  // namespace

std::vector<Polyline2> stroke_text(std::string_view text, double height_mm, Vec2 origin, double angle_rad) {
  check_text(text, height_mm);
  if (!std::isfinite(angle_rad)) throw InputError("stroke_text: angle is not finite");
  if (!origin.allFinite()) throw InputError("stroke_text: origin is not finite");
  const double scale = height_mm / kGridHeight;
  const double c = std::cos(angle_rad), s = std::sin(angle_rad);
  const Font& f = font();
  std::vector<Polyline2> out;
  for (size_t k = 0; k < text.size(); ++k) {
    const double cell_x = double(k) * kStrokeGlyphAdvance * height_mm;
    for (const Polyline2& stroke : f.glyphs[static_cast<unsigned char>(text[k])]) {
      Polyline2 line;
      line.reserve(stroke.size());
      for (const Vec2& g : stroke) {
        const double x = cell_x + scale * g.x(), y = scale * g.y();
        line.emplace_back(origin.x() + c * x - s * y, origin.y() + s * x + c * y);
      }
      out.push_back(std::move(line));
    }
  }
  return out;
}

Vec2 text_extent(std::string_view text, double height_mm) {
  check_text(text, height_mm);
  if (text.empty()) return Vec2(0.0, 0.0);
  static_assert(kStrokeGlyphWidth * kGridHeight - kGridWidth < 1e-12 &&
                    kGridWidth - kStrokeGlyphWidth * kGridHeight < 1e-12,
                "glyph grid and cell width disagree");
  const double cells = double(text.size() - 1) * kStrokeGlyphAdvance + kStrokeGlyphWidth;
  return Vec2(cells * height_mm, height_mm);
}

}  // namespace fabkit::joinery
