// Laser-cut sheets: kerf offsets against closed forms, stroke-font cells, packing validity on real
// outlines (inside margin, pairwise spacing, usage, sheet lower bound), and SVG/DXF files checked
// by independent readers (python's XML parser, rsvg-convert, ezdxf) where they are installed.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <numbers>
#include <random>
#include <sstream>

#include "core/error.h"
#include "core/polygon2.h"
#include "joinery/sheet_files.h"
#include "joinery/sheet_labels.h"
#include "joinery/sheets.h"
#include "joinery/stroke_font.h"
#include "testing.h"

namespace fabkit::joinery {
namespace {


Polygon2 rect(double x0, double y0, double w, double h) {
  return {{x0, y0}, {x0 + w, y0}, {x0 + w, y0 + h}, {x0, y0 + h}};
}

Polygon2 reversed(Polygon2 p) {
  std::reverse(p.begin(), p.end());
  return p;
}

Polygon2 disk(double cx, double cy, double r, int n) {
  Polygon2 p;
  for (int k = 0; k < n; ++k)
    p.emplace_back(cx + r * std::cos(2 * std::numbers::pi * k / n), cy + r * std::sin(2 * std::numbers::pi * k / n));
  return p;
}

// An L: w × h box minus its upper-right (w − t) × (h − t) corner.
Polygon2 l_shape(double w, double h, double t) { return {{0, 0}, {w, 0}, {w, t}, {t, t}, {t, h}, {0, h}}; }

struct Box {
  Vec2 lo = Vec2::Constant(INFINITY), hi = Vec2::Constant(-INFINITY);
  void add(const Vec2& p) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
};

Box box_of(const Polygons2& polys) {
  Box b;
  for (const Polygon2& ring : polys)
    for (const Vec2& p : ring) b.add(p);
  return b;
}

double point_segment_distance(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / std::max(ab.squaredNorm(), 1e-300), 0.0, 1.0);
  return (a + t * ab - p).norm();
}

// Least distance between the boundaries of two ring sets: for boundaries that do not cross it is
// reached at a vertex of one and an edge of the other.
double boundary_distance(const Polygons2& a, const Polygons2& b) {
  double best = INFINITY;
  const auto one_way = [&best](const Polygons2& from, const Polygons2& to) {
    for (const Polygon2& ring : to)
      for (size_t e = 0; e < ring.size(); ++e)
        for (const Polygon2& other : from)
          for (const Vec2& p : other)
            best = std::min(best, point_segment_distance(p, ring[e], ring[(e + 1) % ring.size()]));
  };
  one_way(a, b);
  one_way(b, a);
  return best;
}

// Everything pack_parts promises, measured on the placed real outlines.
void expect_valid_packing(const std::vector<Part>& parts, const Packing& packing, const SheetOptions& o) {
  ASSERT_EQ(packing.placements.size(), parts.size());
  std::vector<Polygons2> placed;
  std::vector<int> per_sheet(std::max(packing.sheets, 0), 0);
  double total_area = 0.0;
  for (size_t k = 0; k < parts.size(); ++k) {
    const Placement& pl = packing.placements[k];
    ASSERT_EQ(pl.part, int(k));
    ASSERT_GE(pl.sheet, 0);
    ASSERT_LT(pl.sheet, packing.sheets);
    ++per_sheet[pl.sheet];
    placed.push_back(placed_cut(parts[k], pl));
    total_area += signed_area(parts[k].cut);
    // Rotation and translation keep the area and the orientation of every ring.
    EXPECT_NEAR(signed_area(placed.back()), signed_area(parts[k].cut), 1e-6);
    const Box b = box_of(placed.back());
    EXPECT_GE(b.lo.x(), o.margin_mm - 1e-6) << parts[k].name;
    EXPECT_GE(b.lo.y(), o.margin_mm - 1e-6) << parts[k].name;
    EXPECT_LE(b.hi.x(), o.width_mm - o.margin_mm + 1e-6) << parts[k].name;
    EXPECT_LE(b.hi.y(), o.height_mm - o.margin_mm + 1e-6) << parts[k].name;
  }
  for (int count : per_sheet) EXPECT_GT(count, 0) << "empty sheet";
  OffsetOptions fine;
  fine.arc_tolerance_mm = 1e-5;
  const double half = 0.5 * o.spacing_mm - 1e-6;
  std::vector<Polygons2> grown;
  for (const Polygons2& p : placed) grown.push_back(offset_polygons(p, half, fine));
  int close_pairs = 0;
  double min_gap = INFINITY;
  for (size_t a = 0; a < parts.size(); ++a)
    for (size_t b = a + 1; b < parts.size(); ++b) {
      if (packing.placements[a].sheet != packing.placements[b].sheet) continue;
      const Box ba = box_of(placed[a]), bb = box_of(placed[b]);
      const Vec2 gap = (ba.lo - bb.hi).cwiseMax(bb.lo - ba.hi);
      if (gap.maxCoeff() >= o.spacing_mm) continue;  // boxes already far enough apart
      ++close_pairs;
      // Grown by spacing/2 each, the parts must not overlap (this also catches one part lying in
      // the material of another, which the boundary distance alone would not).
      EXPECT_LT(std::abs(signed_area(polygon_intersection(grown[a], grown[b]))), 1e-9)
          << parts[a].name << " and " << parts[b].name << " overlap";
      const double distance = boundary_distance(placed[a], placed[b]);
      min_gap = std::min(min_gap, distance);
      EXPECT_GE(distance, o.spacing_mm - 1e-6) << parts[a].name << " and " << parts[b].name;
    }
  const double sheet_area = o.width_mm * o.height_mm;
  EXPECT_NEAR(packing.usage, total_area / (packing.sheets * sheet_area), 1e-12);
  EXPECT_GE(packing.sheets, int(std::ceil(total_area / sheet_area - 1e-9)));
  std::cout << "[ packing ] " << parts.size() << " parts, " << packing.sheets << " sheets (area bound "
            << std::ceil(total_area / sheet_area) << "), usage " << packing.usage << ", " << close_pairs
            << " pairs with boxes nearer than spacing checked on outlines, least gap " << min_gap << " mm\n";
}

std::vector<Part> random_parts(int n, unsigned seed) {
  std::mt19937 rng(seed);
  const auto uni = [&rng](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  std::vector<Part> parts;
  for (int k = 0; k < n; ++k) {
    Part p;
    p.id = 100 + k;
    switch (k % 3) {
      case 0: {
        const double w = uni(30, 200), h = uni(20, 120);
        p.name = "R" + std::to_string(k);
        p.cut = {rect(0, 0, w, h)};
        if (k % 2 == 0)
          p.cut.push_back(reversed(rect(0.5 * w - 1.5, 0.5 * h, 3, 0.5 * h)));  // a slit from the top
        break;
      }
      case 1: {
        const double w = uni(50, 180), h = uni(50, 180), t = uni(15, 35);
        p.name = "L" + std::to_string(k);
        p.cut = {l_shape(w, h, t)};
        break;
      }
      default: {
        const double r = uni(15, 60);
        p.name = "D" + std::to_string(k);
        p.cut = {disk(0, 0, r, 48)};
        if (k % 4 == 2) p.cut.push_back(reversed(disk(0, 0, 0.5 * r, 32)));  // a ring
        break;
      }
    }
    // Part frames are arbitrary: move and turn each one so that packing cannot rely on origins.
    const double a = uni(-std::numbers::pi, std::numbers::pi), c = std::cos(a), s = std::sin(a);
    const Vec2 t(uni(-500, 500), uni(-500, 500));
    for (Polygon2& ring : p.cut)
      for (Vec2& q : ring) q = Vec2(c * q.x() - s * q.y(), s * q.x() + c * q.y()) + t;
    parts.push_back(std::move(p));
  }
  return parts;
}

// --- kerf -----------------------------------------------------------------------------------

TEST(Kerf, RectangleWithSlitGrowsOutsideAndShrinksSlitExactly) {
  // 10 × 20 plate with a 3 × 5 slit; kerf 0.2 moves every edge 0.1 into the waste.
  const Polygons2 plate = {rect(0, 0, 10, 20), reversed(rect(3.5, 7.5, 3, 5))};
  ASSERT_NEAR(signed_area(plate), 200.0 - 15.0, 1e-12);
  const Polygons2 k = kerf_compensate(plate, 0.2);
  ASSERT_EQ(k.size(), 2u);
  const Polygon2& outer = signed_area(k[0]) > 0 ? k[0] : k[1];
  const Polygon2& slit = signed_area(k[0]) > 0 ? k[1] : k[0];
  EXPECT_NEAR(signed_area(outer), 10.2 * 20.2, 1e-9);  // mitred: still a rectangle
  EXPECT_NEAR(signed_area(slit), -2.8 * 4.8, 1e-9);
  EXPECT_NEAR(signed_area(k), 10.2 * 20.2 - 2.8 * 4.8, 1e-9);
  EXPECT_EQ(outer.size(), 4u);
  EXPECT_EQ(slit.size(), 4u);
  const Box bo = box_of({outer}), bs = box_of({slit});
  EXPECT_NEAR(bo.lo.x(), -0.1, 1e-9);
  EXPECT_NEAR(bo.lo.y(), -0.1, 1e-9);
  EXPECT_NEAR(bo.hi.x(), 10.1, 1e-9);
  EXPECT_NEAR(bo.hi.y(), 20.1, 1e-9);
  EXPECT_NEAR(bs.lo.x(), 3.6, 1e-9);
  EXPECT_NEAR(bs.lo.y(), 7.6, 1e-9);
  EXPECT_NEAR(bs.hi.x(), 6.4, 1e-9);
  EXPECT_NEAR(bs.hi.y(), 12.4, 1e-9);
}

TEST(Kerf, ZeroKeepsNegativeThrowsAndTooWideClosesTheSlit) {
  const Polygons2 plate = {rect(0, 0, 10, 20), reversed(rect(3.5, 7.5, 3, 5))};
  EXPECT_NEAR(signed_area(kerf_compensate(plate, 0.0)), 185.0, 1e-9);
  EXPECT_THROW(kerf_compensate(plate, -0.1), InputError);
  EXPECT_THROW(kerf_compensate(plate, NAN), InputError);
  // A 3.2 mm kerf is wider than the 3 mm slit: the beam alone cuts it, the path has no slit.
  const Polygons2 wide = kerf_compensate(plate, 3.2);
  ASSERT_EQ(wide.size(), 1u);
  EXPECT_NEAR(signed_area(wide), 13.2 * 23.2, 1e-9);
}

// --- stroke font ----------------------------------------------------------------------------

TEST(StrokeFont, EveryGlyphStaysInItsCellAndIsDistinct) {
  const double h = 6.0;
  std::vector<std::vector<Polyline2>> glyphs;
  for (char c : kStrokeFontCharacters) {
    const std::string s(1, c);
    const std::vector<Polyline2> strokes = stroke_text(s, h, Vec2(0, 0));
    if (c == ' ')
      EXPECT_TRUE(strokes.empty());
    else
      EXPECT_FALSE(strokes.empty()) << s;
    for (const Polyline2& line : strokes) {
      EXPECT_GE(line.size(), 2u) << s;
      for (const Vec2& p : line) {
        EXPECT_GE(p.x(), -1e-12) << s;
        EXPECT_LE(p.x(), kStrokeGlyphWidth * h + 1e-12) << s;
        EXPECT_GE(p.y(), -1e-12) << s;
        EXPECT_LE(p.y(), h + 1e-12) << s;
      }
    }
    const Vec2 e = text_extent(s, h);
    EXPECT_DOUBLE_EQ(e.x(), kStrokeGlyphWidth * h);
    EXPECT_DOUBLE_EQ(e.y(), h);
    glyphs.push_back(strokes);
  }
  for (size_t a = 0; a < glyphs.size(); ++a)
    for (size_t b = a + 1; b < glyphs.size(); ++b)
      EXPECT_NE(glyphs[a], glyphs[b]) << kStrokeFontCharacters[a] << " and " << kStrokeFontCharacters[b];
}

TEST(StrokeFont, TextIsGlyphsAtAdvanceStepsScaledAndRotated) {
  const std::string text = "W#12-AB/3:.0";
  const Vec2 origin(7.0, -3.0);
  const double angle = 0.7, c = std::cos(angle), s = std::sin(angle);
  for (double h : {2.5, 5.0, 10.0}) {
    const std::vector<Polyline2> whole = stroke_text(text, h, origin, angle);
    // Character k is the lone glyph moved to its cell along the rotated baseline.
    std::vector<Polyline2> pieces;
    for (size_t k = 0; k < text.size(); ++k) {
      const Vec2 cell = origin + double(k) * kStrokeGlyphAdvance * h * Vec2(c, s);
      for (const Polyline2& line : stroke_text(text.substr(k, 1), h, cell, angle)) pieces.push_back(line);
    }
    ASSERT_EQ(whole.size(), pieces.size());
    for (size_t l = 0; l < whole.size(); ++l) {
      ASSERT_EQ(whole[l].size(), pieces[l].size());
      for (size_t q = 0; q < whole[l].size(); ++q) EXPECT_LT((whole[l][q] - pieces[l][q]).norm(), 1e-9);
    }
    // Unrotated, the strokes fill the extent box exactly ('W' and '0' reach its edges).
    Box b;
    for (const Polyline2& line : stroke_text(text, h, Vec2(0, 0)))
      for (const Vec2& p : line) b.add(p);
    const Vec2 e = text_extent(text, h);
    EXPECT_NEAR(b.lo.x(), 0.0, 1e-12);
    EXPECT_NEAR(b.lo.y(), 0.0, 1e-12);
    EXPECT_NEAR(b.hi.x(), e.x(), 1e-9);
    EXPECT_NEAR(b.hi.y(), e.y(), 1e-9);
    EXPECT_NEAR(e.x(), ((text.size() - 1) * kStrokeGlyphAdvance + kStrokeGlyphWidth) * h, 1e-9);
    const Vec2 e2 = text_extent(text, 2 * h);
    EXPECT_NEAR(e2.x(), 2 * e.x(), 1e-9);
    EXPECT_NEAR(e2.y(), 2 * e.y(), 1e-9);
  }
  EXPECT_EQ(text_extent("", 5.0), Vec2(0, 0));
}

TEST(StrokeFont, UnknownCharactersAndBadHeightsThrow) {
  for (const char* bad : {"part a", "A@B", "A\nB", "\xc3\xa9"}) {
    EXPECT_THROW(stroke_text(bad, 5.0, Vec2(0, 0)), InputError) << bad;
    EXPECT_THROW(text_extent(bad, 5.0), InputError) << bad;
  }
  try {
    stroke_text("AB?", 5.0, Vec2(0, 0));
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'?' at position 3"), std::string::npos) << e.what();
  }
  EXPECT_THROW(stroke_text("A", 0.0, Vec2(0, 0)), InputError);
  EXPECT_THROW(stroke_text("A", -1.0, Vec2(0, 0)), InputError);
  EXPECT_THROW(text_extent("A", NAN), InputError);
}

// --- labels ---------------------------------------------------------------------------------

// Every engraved point lies in the material of `part`, at least `clearance` from every cut line.
void expect_label_inside(const Part& part, double clearance) {
  ASSERT_FALSE(part.engrave.empty());
  for (const Polyline2& line : part.engrave)
    for (const Vec2& p : line) {
      const Polygon2 dot = rect(p.x() - 1e-4, p.y() - 1e-4, 2e-4, 2e-4);
      EXPECT_NEAR(signed_area(polygon_intersection({dot}, part.cut)), 4e-8, 1e-12) << "outside material";
      for (const Polygon2& ring : part.cut)
        for (size_t e = 0; e < ring.size(); ++e)
          EXPECT_GE(point_segment_distance(p, ring[e], ring[(e + 1) % ring.size()]), clearance - 1e-9);
    }
}

Box engrave_box(const Part& part, double angle = 0.0) {
  Box b;
  const double c = std::cos(-angle), s = std::sin(-angle);
  for (const Polyline2& line : part.engrave)
    for (const Vec2& p : line) b.add(Vec2(c * p.x() - s * p.y(), s * p.x() + c * p.y()));
  return b;
}

TEST(Label, StaysInTheMaterialAvoidingTheSlit) {
  // The slit runs through the middle, where the centroid is: the label must move beside it.
  Part plate{1, "P", {rect(0, 0, 80, 50), reversed(rect(38.5, 5, 3, 45))}, {}};
  const LabelOptions options;
  ASSERT_TRUE(add_label(plate, "#12", options));
  expect_label_inside(plate, options.clearance_mm);
  const Box b = engrave_box(plate);
  EXPECT_NEAR(b.hi.y() - b.lo.y(), 5.0, 1e-9);  // full height: '#12' spans the cap height
}

TEST(Label, ShrinksToFitAThinStripAndFailsOnATinyPart) {
  Part strip{2, "S", {rect(0, 0, 100, 6.5)}, {}};
  LabelOptions options;
  ASSERT_TRUE(add_label(strip, "#7", options));
  expect_label_inside(strip, options.clearance_mm);
  const Box b = engrave_box(strip);
  EXPECT_NEAR(b.hi.y() - b.lo.y(), 4.0, 1e-9);  // 5 mm does not fit in 6.5 − 2 × 1, 0.8 × 5 does
  Part tiny{3, "T", {rect(0, 0, 3, 3)}, {}};
  EXPECT_FALSE(add_label(tiny, "#7", options));
  EXPECT_TRUE(tiny.engrave.empty());
  EXPECT_THROW(add_label(strip, "#x", options), InputError);
  options.min_height_mm = 6;
  EXPECT_THROW(add_label(strip, "#7", options), InputError);
}

TEST(Label, RunsAlongATiltedBar) {
  const double a = std::numbers::pi / 6, c = std::cos(a), s = std::sin(a);
  Part bar{4, "B", {rect(0, 0, 200, 12)}, {}};
  for (Vec2& q : bar.cut[0]) q = Vec2(c * q.x() - s * q.y(), s * q.x() + c * q.y());
  ASSERT_TRUE(add_label(bar, "W7", LabelOptions{}));  // both glyphs span their whole cell
  expect_label_inside(bar, 1.0);
  // In the bar's own frame the text is 5 high and (1 + 2/3)·5 long: it runs along the bar.
  const Box b = engrave_box(bar, a);
  EXPECT_NEAR(b.hi.y() - b.lo.y(), 5.0, 1e-9);
  EXPECT_NEAR(b.hi.x() - b.lo.x(), 5.0 * (kStrokeGlyphAdvance + kStrokeGlyphWidth), 1e-9);
}

// --- packing --------------------------------------------------------------------------------

TEST(Packing, SixtyRandomPartsAreValidOnRealOutlines) {
  const std::vector<Part> parts = random_parts(60, 20240611);
  const SheetOptions options;  // 600 × 400, spacing 3, margin 5
  const auto t0 = std::chrono::steady_clock::now();
  const Packing packing = pack_parts(parts, options);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::cout << "[ packing ] pack_parts took " << seconds << " s\n";
  expect_valid_packing(parts, packing, options);
  // FABKIT_DUMP_DIR=folder writes the sheets as SVG, to look at a failure or a change in quality.
  if (const char* dump = std::getenv("FABKIT_DUMP_DIR"))
    for (int s = 0; s < packing.sheets; ++s)
      write_sheet_svg(std::string(dump) + "/random60_sheet" + std::to_string(s + 1) + ".svg", parts, packing,
                      s, options);
  // Same input, same answer (no hidden state, no randomness).
  const Packing again = pack_parts(parts, options);
  ASSERT_EQ(again.sheets, packing.sheets);
  for (size_t k = 0; k < parts.size(); ++k) {
    EXPECT_EQ(again.placements[k].sheet, packing.placements[k].sheet);
    EXPECT_EQ(again.placements[k].offset, packing.placements[k].offset);
  }
}

TEST(Packing, WithoutRotationAnglesStayZeroAndResultIsValid) {
  const std::vector<Part> parts = random_parts(30, 7);
  SheetOptions options;
  options.rotate = false;
  options.spacing_mm = 6;
  options.margin_mm = 12;
  const Packing packing = pack_parts(parts, options);
  for (const Placement& pl : packing.placements) EXPECT_EQ(pl.angle_rad, 0.0);
  expect_valid_packing(parts, packing, options);
}

TEST(Packing, TiltedPartFitsOnlyAtItsMinimumAreaRectangleAngle) {
  // 580 × 300 turned by 30°: its bounding box (652 × 550) fits no 90° step of a 600 × 400 sheet.
  Part p{1, "tilted", {rect(0, 0, 580, 300)}, {}};
  const double a = std::numbers::pi / 6, c = std::cos(a), s = std::sin(a);
  for (Vec2& q : p.cut[0]) q = Vec2(c * q.x() - s * q.y(), s * q.x() + c * q.y());
  const SheetOptions options;
  const Packing packing = pack_parts({p}, options);
  ASSERT_EQ(packing.sheets, 1);
  const double turned = std::fmod(packing.placements[0].angle_rad + a, std::numbers::pi / 2);
  EXPECT_LT(std::min(turned, std::numbers::pi / 2 - turned), 1e-9);
  expect_valid_packing({p}, packing, options);
  SheetOptions fixed = options;
  fixed.rotate = false;
  EXPECT_THROW(pack_parts({p}, fixed), InputError);
}

TEST(Packing, SmallPartGoesIntoTheHoleOfARing) {
  // The ring fills a 212 × 212 sheet; the square fits only inside its hole, which a bounding-box
  // packer would never use.
  const std::vector<Part> parts = {{1, "ring", {disk(0, 0, 100, 128), reversed(disk(0, 0, 80, 96))}, {}},
                                   {2, "square", {rect(0, 0, 40, 40)}, {}}};
  SheetOptions options;
  options.width_mm = options.height_mm = 212;
  const Packing packing = pack_parts(parts, options);
  EXPECT_EQ(packing.sheets, 1);
  expect_valid_packing(parts, packing, options);
}

TEST(Packing, PartLargerThanTheSheetAndBadOptionsThrow) {
  const std::vector<Part> parts = {{1, "small", {rect(0, 0, 10, 10)}, {}},
                                   {2, "huge", {rect(0, 0, 700, 20)}, {}}};
  try {
    pack_parts(parts, SheetOptions{});
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("part huge (700 x 20 mm) does not fit the 600 x 400 mm sheet"),
              std::string::npos)
        << e.what();
  }
  // 590 × 390 fits exactly inside the 5 mm margin; 1 µm more does not.
  EXPECT_EQ(pack_parts({{3, "exact", {rect(0, 0, 590, 390)}, {}}}, SheetOptions{}).sheets, 1);
  EXPECT_THROW(pack_parts({{4, "over", {rect(0, 0, 590.001, 390)}, {}}}, SheetOptions{}), InputError);
  EXPECT_THROW(pack_parts({{5, "clockwise", {reversed(rect(0, 0, 10, 10))}, {}}}, SheetOptions{}),
               InputError);
  EXPECT_THROW(pack_parts({{6, "empty", {}, {}}}, SheetOptions{}), InputError);
  SheetOptions bad;
  bad.spacing_mm = -1;
  EXPECT_THROW(pack_parts(parts, bad), InputError);
  bad = SheetOptions{};
  bad.margin_mm = 300;
  EXPECT_THROW(pack_parts(parts, bad), InputError);
  bad = SheetOptions{};
  bad.grid_mm = 1e-4;  // 6e6 × 4e6 cells
  EXPECT_THROW(pack_parts(parts, bad), InputError);
  EXPECT_EQ(pack_parts({}, SheetOptions{}).sheets, 0);
}

// --- files ----------------------------------------------------------------------------------

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

size_t count(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

// Runs a shell command, returning its exit status and (in *output) what it printed.
int run(const std::string& command, std::string* output) {
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (!pipe) return -1;
  char buf[4096];
  output->clear();
  while (size_t n = fread(buf, 1, sizeof buf, pipe)) output->append(buf, n);
  const int status = pclose(pipe);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// A Python interpreter that can import `module`, or "" (Debian's /usr/bin/python3 first: the
// python3 on PATH may be another installation without the Debian packages).
std::string python_with(const std::string& module) {
  std::string out;
  for (const char* py : {"/usr/bin/python3", "python3"})
    if (run(std::string(py) + " -c 'import " + module + "'", &out) == 0) return py;
  return "";
}

// A packed sheet with labels: a plate with a slit, an L and a ring, each engraved with its name.
struct Fixture {
  std::vector<Part> parts;
  SheetOptions options;
  Packing packing;
  size_t rings = 0, engraves = 0, cut_vertices = 0;

  Fixture() {
    parts = {{1, "P1", {rect(0, 0, 80, 50), reversed(rect(38.5, 25, 3, 25))}, {}},
             {2, "L2", {l_shape(90, 70, 25)}, {}},
             {3, "R3", {disk(0, 0, 40, 64), reversed(disk(0, 0, 15, 32))}, {}}};
    for (size_t k = 0; k < parts.size(); ++k) {
      EXPECT_TRUE(add_label(parts[k], "#" + parts[k].name));
      engraves += parts[k].engrave.size();
      rings += parts[k].cut.size();
      for (const Polygon2& ring : parts[k].cut) cut_vertices += ring.size();
    }
    packing = pack_parts(parts, options);
  }
};

TEST(SheetFiles, SvgHasMillimetreGroupsAndIsNotMirrored) {
  const Fixture f;
  ASSERT_EQ(f.packing.sheets, 1);
  const std::string dir = testing::temp_dir();
  const std::string path = dir + "/sheet1.svg";
  write_sheet_svg(path, f.parts, f.packing, 0, f.options);
  const std::string svg = read_text(path);
  for (const char* must : {"width=\"600mm\"", "height=\"400mm\"", "viewBox=\"0 0 600 400\"", "<g id=\"cut\"",
                           "<g id=\"engrave\"", "<g id=\"sheet\"", "stroke=\"#ff0000\"", "stroke=\"#0000ff\"",
                           "stroke-width=\"0.1\""})
    EXPECT_NE(svg.find(must), std::string::npos) << must;
  EXPECT_EQ(count(svg, "fill=\""), count(svg, "fill=\"none\""));
  const size_t cut_at = svg.find("<g id=\"cut\""), engrave_at = svg.find("<g id=\"engrave\"");
  const std::string cut_group = svg.substr(cut_at, svg.find("</g>", cut_at) - cut_at);
  const std::string engrave_group = svg.substr(engrave_at, svg.find("</g>", engrave_at) - engrave_at);
  EXPECT_EQ(count(cut_group, "<path"), f.rings);
  EXPECT_EQ(count(cut_group, " Z\""), f.rings);
  EXPECT_EQ(count(engrave_group, "<path"), f.engraves);
  EXPECT_EQ(count(engrave_group, "Z"), 0u);

  // y must be flipped, not mirrored: a square placed at sheet (20, 30) starts at SVG (20, 370).
  std::vector<Part> one = {{9, "SQ", {rect(0, 0, 10, 10)}, {}}};
  Packing manual{1, {{0, 0, 0.0, Vec2(20, 30)}}, 100.0 / (600 * 400)};
  SheetOptions no_border;
  no_border.sheet_border = false;
  write_sheet_svg(path, one, manual, 0, no_border);
  const std::string square = read_text(path);
  EXPECT_NE(square.find("d=\"M20,370 L30,370 30,360 20,360 Z\""), std::string::npos) << square;
  EXPECT_EQ(square.find("id=\"sheet\""), std::string::npos);
  EXPECT_THROW(write_sheet_svg(path, one, manual, 1, no_border), InputError);
}

TEST(SheetFiles, SvgIsWellFormedXml) {
  const Fixture f;
  const std::string path = testing::temp_dir() + "/sheet.svg";
  write_sheet_svg(path, f.parts, f.packing, 0, f.options);
  const std::string py = python_with("xml.dom.minidom");
  FABKIT_REQUIRE_TOOL(!py.empty(), "python3 with xml.dom.minidom (Debian python3)");
  std::string out;
  EXPECT_EQ(run(py + " -c 'import xml.dom.minidom,sys; xml.dom.minidom.parse(sys.argv[1])' " + path, &out), 0)
      << out;
}

TEST(SheetFiles, SvgRendersWithRsvg) {
  const Fixture f;
  const std::string dir = testing::temp_dir();
  write_sheet_svg(dir + "/sheet.svg", f.parts, f.packing, 0, f.options);
  std::string out;
  FABKIT_REQUIRE_TOOL(testing::have_program("rsvg-convert"), "rsvg-convert (Debian librsvg2-bin)");
  // 600 px for the 600 mm sheet: 1 px per mm, y down.
  ASSERT_EQ(run("rsvg-convert -w 600 -o " + dir + "/sheet.png " + dir + "/sheet.svg", &out), 0) << out;
  const testing::PngColours png = testing::png_colours(dir + "/sheet.png");
  ASSERT_TRUE(png.ok) << png.error;
  EXPECT_EQ(png.width, 600);
  EXPECT_EQ(png.height, 400);
  // The red cut lines span exactly the placed parts; the blue labels lie within them.
  Vec2 lo = Vec2::Constant(1e9), hi = Vec2::Constant(-1e9);
  for (const Placement& pl : f.packing.placements)
    for (const Polygon2& ring : placed_cut(f.parts[pl.part], pl))
      for (const Vec2& p : ring) {
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
      }
  EXPECT_GT(png.reddish.count, 300);
  EXPECT_NEAR(png.reddish.x0, lo.x(), 2.0);
  EXPECT_NEAR(png.reddish.x1, hi.x(), 2.0);
  EXPECT_NEAR(png.reddish.y0, 400 - hi.y(), 2.0);  // not mirrored: sheet y up is picture y down
  EXPECT_NEAR(png.reddish.y1, 400 - lo.y(), 2.0);
  EXPECT_GT(png.bluish.count, 20);
  EXPECT_GE(png.bluish.x0, png.reddish.x0);
  EXPECT_LE(png.bluish.x1, png.reddish.x1);
  EXPECT_GE(png.bluish.y0, png.reddish.y0);
  EXPECT_LE(png.bluish.y1, png.reddish.y1);
}

TEST(SheetFiles, DxfHasLayersAndOnePolylinePerRingOrStroke) {
  const Fixture f;
  const std::string path = testing::temp_dir() + "/sheet.dxf";
  write_sheet_dxf(path, f.parts, f.packing, 0, f.options);
  const std::string dxf = read_text(path);
  EXPECT_EQ(count(dxf, "\nPOLYLINE\n"), f.rings + f.engraves);
  EXPECT_EQ(count(dxf, "\nSEQEND\n"), f.rings + f.engraves);
  EXPECT_EQ(count(dxf, "\nLAYER\n2\nCUT\n70\n0\n62\n1\n"), 1u);
  EXPECT_EQ(count(dxf, "\nLAYER\n2\nENGRAVE\n70\n0\n62\n5\n"), 1u);
  EXPECT_NE(dxf.find("$INSUNITS\n70\n4\n"), std::string::npos);
  EXPECT_TRUE(dxf.ends_with("0\nEOF\n"));
}

TEST(SheetFiles, DxfLoadsInEzdxf) {
  const Fixture f;
  const std::string dir = testing::temp_dir();
  const std::string path = dir + "/sheet.dxf";
  write_sheet_dxf(path, f.parts, f.packing, 0, f.options);
  const std::string py = python_with("ezdxf");
  FABKIT_REQUIRE_TOOL(!py.empty(), "python3 with ezdxf (Debian python3-ezdxf)");
  {
    std::ofstream script(dir + "/check.py");
    script << R"(import sys, ezdxf
doc = ezdxf.readfile(sys.argv[1])
rings, strokes, vertices = map(int, sys.argv[2:5])
w, h, m = map(float, sys.argv[5:8])
layers = {layer.dxf.name: layer.dxf.color for layer in doc.layers}
assert layers.get('CUT') == 1 and layers.get('ENGRAVE') == 5, layers
msp = doc.modelspace()
cut = [e for e in msp if e.dxf.layer == 'CUT']
engrave = [e for e in msp if e.dxf.layer == 'ENGRAVE']
assert len(cut) == rings and len(engrave) == strokes, (len(cut), len(engrave))
assert all(e.dxftype() == 'POLYLINE' and e.is_closed for e in cut)
assert all(e.dxftype() == 'POLYLINE' and not e.is_closed for e in engrave)
assert sum(len(e.vertices) for e in cut) == vertices
for e in cut + engrave:
    for v in e.vertices:
        x, y = v.dxf.location.x, v.dxf.location.y
        assert m - 1e-3 <= x <= w - m + 1e-3 and m - 1e-3 <= y <= h - m + 1e-3, (x, y)
assert doc.header.get('$INSUNITS') == 4, doc.header.get('$INSUNITS')
print('ezdxf', ezdxf.__version__, 'ok')
)";
  }
  std::string out;
  const std::string args = " " + std::to_string(f.rings) + " " + std::to_string(f.engraves) + " " +
                           std::to_string(f.cut_vertices) + " 600 400 5";
  EXPECT_EQ(run(py + " " + dir + "/check.py " + path + args, &out), 0) << out;
  std::cout << out;
}

TEST(SheetFiles, UnwritablePathThrowsInputError) {
  const Fixture f;
  const std::string path = testing::temp_dir() + "/missing/folder/sheet.svg";
  for (int format = 0; format < 2; ++format) {
    try {
      if (format == 0)
        write_sheet_svg(path, f.parts, f.packing, 0, f.options);
      else
        write_sheet_dxf(path, f.parts, f.packing, 0, f.options);
      FAIL() << "no throw";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(path + ": cannot write"), std::string::npos) << e.what();
    }
  }
  EXPECT_FALSE(std::filesystem::exists(path));
}

}  // namespace
}  // namespace fabkit::joinery
