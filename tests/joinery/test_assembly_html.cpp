// Assembly guide: a synthetic 3 + 3 waffle written as assembly.html, checked for one picture per
// step plus the finished structure, the pieces drawn per step, coordinates inside each viewBox,
// rendering of every inline SVG by rsvg-convert, the step lines and XML escaping; and the
// orthographic projection against |cos| of the angle between view and plane normal.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "core/error.h"
#include "core/polygon2.h"
#include "joinery/assembly_html.h"
#include "testing.h"

namespace fabkit::joinery {
namespace {

Polygon2 rect(double x0, double y0, double x1, double y1) { return {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}; }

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

int run(const std::string& command, std::string* output) {
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (!pipe) return -1;
  char buf[4096];
  output->clear();
  while (size_t n = fread(buf, 1, sizeof buf, pipe)) output->append(buf, n);
  const int status = pclose(pipe);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// Every "<svg ...</svg>" of the page, in order.
std::vector<std::string> svgs_of(const std::string& html) {
  std::vector<std::string> out;
  for (size_t at = html.find("<svg"); at != std::string::npos; at = html.find("<svg", at + 1)) {
    const size_t end = html.find("</svg>", at);
    if (end == std::string::npos) break;
    out.push_back(html.substr(at, end + 6 - at));
  }
  return out;
}

// Values of every attribute `name="..."` in `text`.
std::vector<std::string> attributes(const std::string& text, const std::string& name) {
  std::vector<std::string> out;
  const std::string key = " " + name + "=\"";
  for (size_t at = text.find(key); at != std::string::npos; at = text.find(key, at + 1)) {
    const size_t start = at + key.size();
    out.push_back(text.substr(start, text.find('"', start) - start));
  }
  return out;
}

// Rings of an SVG path "M x,y L x,y x,y Z M ...".
std::vector<Polygon2> rings_of(const std::string& d) {
  std::vector<Polygon2> rings;
  std::istringstream in(d);
  std::string token;
  while (in >> token) {
    if (token[0] == 'M') rings.emplace_back();
    if (token == "Z") continue;
    if (token[0] == 'M' || token[0] == 'L') token = token.substr(1);
    const size_t comma = token.find(',');
    EXPECT_NE(comma, std::string::npos) << d;
    if (comma == std::string::npos || rings.empty()) continue;
    rings.back().emplace_back(std::stod(token.substr(0, comma)), std::stod(token.substr(comma + 1)));
  }
  return rings;
}

std::vector<std::string> piece_paths(const std::string& svg) {
  std::vector<std::string> out;
  for (size_t at = svg.find("<path class=\"piece"); at != std::string::npos;
       at = svg.find("<path class=\"piece", at + 1)) {
    const size_t d = svg.find(" d=\"", at) + 4;
    out.push_back(svg.substr(d, svg.find('"', d) - d));
  }
  return out;
}

// 3 + 3 waffle, 100 × 60 mm plates: X1..X3 (planes x = −30, 0, 30) stand with slits open upwards,
// Y1..Y3 (y = −30, 0, 30) are lowered onto them (−z) with slits open downwards. X2 has a hole.
struct Waffle {
  std::vector<AssemblyPieceView> pieces;
  std::vector<AssemblyStepView> steps;

  Waffle() {
    const double at[] = {-30, 0, 30};
    for (int k = 0; k < 3; ++k) {
      AssemblyPieceView p;
      p.plane.origin = Vec3(at[k], 0, 0);
      p.plane.u = Vec3::UnitY();
      p.plane.v = Vec3::UnitZ();
      Polygons2 cut;
      for (double y : at) cut.push_back(rect(y - 1.5, 30, y + 1.5, 61));
      if (k == 1) cut.push_back(rect(-45, 10, -38, 20));
      p.region = polygon_difference({rect(-50, 0, 50, 60)}, cut);
      p.name = "X" + std::to_string(k + 1);
      p.sheet = 1;
      p.color = {0.9f, 0.3f + 0.2f * k, 0.2f};
      pieces.push_back(p);
      steps.push_back({k, Vec3::Zero(), {}, "stand it upright (slits open upwards)"});
    }
    for (int k = 0; k < 3; ++k) {
      AssemblyPieceView p;
      p.plane.origin = Vec3(0, at[k], 0);
      p.plane.u = Vec3::UnitX();
      p.plane.v = Vec3::UnitZ();
      Polygons2 cut;
      for (double x : at) cut.push_back(rect(x - 1.5, -1, x + 1.5, 30));
      p.region = polygon_difference({rect(-50, 0, 50, 60)}, cut);
      p.name = "Y" + std::to_string(k + 1);
      p.sheet = 2;
      p.color = {0.2f, 0.4f + 0.2f * k, 0.9f};
      pieces.push_back(p);
      steps.push_back({3 + k, Vec3(0, 0, -1), {"X1", "X2", "X3"}, ""});
    }
  }
};

struct Written {
  std::string dir, path, html;
  std::vector<std::string> svgs;
};

Written write(const Waffle& w, const std::string& title = "Waffle", const AssemblyHtmlOptions& options = {}) {
  Written out;
  out.dir = testing::temp_dir();
  out.path = out.dir + "/assembly.html";
  write_assembly_html(out.path, w.pieces, w.steps, title, options);
  out.html = read_text(out.path);
  out.svgs = svgs_of(out.html);
  return out;
}

TEST(AssemblyHtml, OnePageWithAPicturePerStepAndTheFinishedStructure) {
  const Waffle w;
  const Written out = write(w);
  size_t files = 0;
  for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator(out.dir)) ++files;
  EXPECT_EQ(files, 1u);
  EXPECT_EQ(out.html.find("<script"), std::string::npos);
  EXPECT_EQ(out.html.find("href="), std::string::npos);  // nothing external
  EXPECT_EQ(out.html.find(" src="), std::string::npos);
  EXPECT_EQ(count(out.html, "<svg"), w.steps.size() + 1);
  ASSERT_EQ(out.svgs.size(), w.steps.size() + 1);
  for (size_t k = 0; k < w.steps.size(); ++k) {
    const std::string& svg = out.svgs[k];
    EXPECT_EQ(count(svg, "class=\"piece "), k + 1) << "step " << k + 1;
    EXPECT_EQ(count(svg, "class=\"piece current\""), 1u);
    EXPECT_EQ(count(svg, "class=\"piece onto\""), k < 3 ? 0u : 3u) << "step " << k + 1;
    EXPECT_EQ(count(svg, "class=\"arrow\""), k < 3 ? 0u : 1u) << "step " << k + 1;
    EXPECT_EQ(count(svg, "fill-rule=\"evenodd\""), k + 1);
    EXPECT_NE(svg.find(">" + w.pieces[w.steps[k].piece].name + "</text>"), std::string::npos);
  }
  EXPECT_EQ(count(out.svgs.back(), "class=\"piece finished\""), w.pieces.size());
  // X2's hole is a second ring of the same path.
  const std::vector<std::string> finished = piece_paths(out.svgs.back());
  size_t rings = 0;
  for (const std::string& d : finished) rings += rings_of(d).size();
  EXPECT_EQ(rings, w.pieces.size() + 1);
  // Every picture shares one frame: the same viewBox everywhere.
  const std::vector<std::string> boxes = attributes(out.html, "viewBox");
  ASSERT_EQ(boxes.size(), out.svgs.size());
  for (const std::string& b : boxes) EXPECT_EQ(b, boxes[0]);
  EXPECT_NE(out.html.find("6 pieces, cut from 2 sheets, assembled in 6 steps."), std::string::npos);
  // FABKIT_DUMP_DIR=folder keeps a copy, to look at the page.
  if (const char* dump = std::getenv("FABKIT_DUMP_DIR"))
    write_assembly_html(std::string(dump) + "/waffle_assembly.html", w.pieces, w.steps, "Waffle");
}

TEST(AssemblyHtml, StepLinesNameEveryPieceOnce) {
  const Waffle w;
  const Written out = write(w);
  EXPECT_EQ(count(out.html, "<p>Step "), w.steps.size());
  for (const AssemblyPieceView& p : w.pieces)
    EXPECT_EQ(count(out.html, ": piece " + p.name + " (sheet " + std::to_string(p.sheet) + ") — "), 1u)
        << p.name;
  EXPECT_NE(out.html.find("<p>Step 1: piece X1 (sheet 1) — stand it upright (slits open upwards)</p>"),
            std::string::npos);
  EXPECT_NE(out.html.find("<p>Step 4: piece Y1 (sheet 2) — plug onto X1, X2, X3 moving along the arrow</p>"),
            std::string::npos);
}

TEST(AssemblyHtml, CoordinatesLieInsideTheViewBox) {
  const Waffle w;
  const Written out = write(w);
  for (size_t k = 0; k < out.svgs.size(); ++k) {
    const std::string& svg = out.svgs[k];
    double x0, y0, width, height;
    ASSERT_EQ(
        std::sscanf(attributes(svg, "viewBox").at(0).c_str(), "%lf %lf %lf %lf", &x0, &y0, &width, &height),
        4);
    EXPECT_EQ(x0, 0.0);
    EXPECT_EQ(y0, 0.0);
    EXPECT_LE(std::max(width, height), 480.0 + 0.1);
    EXPECT_GE(std::max(width, height), 470.0);
    size_t points = 0;
    const auto check = [&](double x, double y) {
      ++points;
      EXPECT_TRUE(x >= 0 && x <= width && y >= 0 && y <= height) << "svg " << k << ": " << x << "," << y;
    };
    for (const std::string& d : attributes(svg, "d"))
      for (const Polygon2& ring : rings_of(d))
        for (const Vec2& p : ring) check(p.x(), p.y());
    for (const char* xs : {"x", "cx"}) {
      const std::vector<std::string> x = attributes(svg, xs), y = attributes(svg, xs[0] == 'c' ? "cy" : "y");
      ASSERT_EQ(x.size(), y.size());
      for (size_t i = 0; i < x.size(); ++i) check(std::stod(x[i]), std::stod(y[i]));
    }
    EXPECT_GT(points, 4 * (k + 1));
  }
}

TEST(AssemblyHtml, EveryInlineSvgRendersWithRsvg) {
  const Waffle w;
  const Written out = write(w);
  std::string log;
  FABKIT_REQUIRE_TOOL(testing::have_program("rsvg-convert"), "rsvg-convert (Debian librsvg2-bin)");
  // Steps 1-3 stand the X pieces, 4-6 lower the Y pieces along −z (a red arrow); the last
  // picture is the finished structure. Each step draws every piece placed so far, so the
  // picture's ink never shrinks.
  int previous_ink = 0;
  for (size_t k = 0; k < out.svgs.size(); ++k) {
    const std::string svg = out.dir + "/step" + std::to_string(k) + ".svg";
    const std::string png = out.dir + "/step" + std::to_string(k) + ".png";
    std::ofstream(svg, std::ios::binary) << out.svgs[k];
    ASSERT_EQ(run("rsvg-convert -o " + png + " " + svg, &log), 0) << "svg " << k << ": " << log;
    const testing::PngColours c = testing::png_colours(png);
    ASSERT_TRUE(c.ok) << c.error;
    EXPECT_GT(c.ink.count, 500) << "svg " << k;
    EXPECT_GE(c.ink.count, previous_ink * 98 / 100) << "svg " << k;
    previous_ink = c.ink.count;
    const bool arrow = k >= 3 && k < w.steps.size();
    if (arrow) EXPECT_GT(c.red.count, 20) << "svg " << k << ": no arrow";
    else EXPECT_EQ(c.red.count, 0) << "svg " << k << ": an arrow where nothing moves";
  }
}

TEST(AssemblyHtml, TextIsEscapedAndThePageIsWellFormedXml) {
  Waffle w;
  w.pieces[4].name = "Y<2>&\"'";
  w.steps[4].note = "lower it <gently> & slowly";
  const Written out = write(w, "Bunny & <friends>");
  EXPECT_NE(out.html.find("<title>Bunny &amp; &lt;friends&gt;</title>"), std::string::npos);
  EXPECT_NE(out.html.find("<h1>Bunny &amp; &lt;friends&gt;</h1>"), std::string::npos);
  EXPECT_NE(out.html.find(
                "Step 5: piece Y&lt;2&gt;&amp;&quot;&#39; (sheet 2) — lower it &lt;gently&gt; &amp; slowly "
                "(onto X1, X2, X3)"),
            std::string::npos);
  EXPECT_EQ(out.html.find("Y<2"), std::string::npos);
  EXPECT_EQ(out.html.find("<gently"), std::string::npos);
  EXPECT_EQ(out.html.find("& "), std::string::npos);
  std::string log;
  for (const char* py : {"/usr/bin/python3", "python3"})
    if (run(std::string(py) + " -c 'import xml.dom.minidom'", &log) == 0) {
      EXPECT_EQ(run(std::string(py) +
                        " -c 'import xml.dom.minidom,sys; xml.dom.minidom.parse(sys.argv[1])' " + out.path,
                    &log),
                0)
          << log;
      return;
    }
  FABKIT_REQUIRE_TOOL(false, "python3 with xml.dom.minidom (Debian python3)");
}

TEST(AssemblyView, FrameIsOrthonormalRightHandedWithZUp) {
  for (const Vec3& d : {Vec3(1, -1, 1), Vec3(0, 0, 1), Vec3(0, 0, -3), Vec3(2, 0.5, -0.3), Vec3(0, 1, 0)}) {
    const AssemblyView v = assembly_view(d);
    EXPECT_NEAR((v.toward_viewer - d.normalized()).norm(), 0, 1e-12);
    EXPECT_NEAR(v.right.norm(), 1, 1e-12);
    EXPECT_NEAR(v.up.norm(), 1, 1e-12);
    EXPECT_NEAR(v.right.dot(v.up), 0, 1e-12);
    EXPECT_NEAR(v.right.dot(v.toward_viewer), 0, 1e-12);
    EXPECT_NEAR((v.right.cross(v.up) - v.toward_viewer).norm(), 0, 1e-12);
    EXPECT_GE(v.up.z(), -1e-12);  // z never points down on screen
  }
  EXPECT_THROW(assembly_view(Vec3::Zero()), InputError);
  EXPECT_THROW(assembly_view(Vec3(NAN, 0, 1)), InputError);
}

TEST(AssemblyView, ProjectedAreaIsTrueAreaTimesCosine) {
  std::mt19937 rng(11);
  std::normal_distribution<double> g;
  const Polygon2 shape = {{0, 0}, {40, 0}, {55, 25}, {20, 40}, {-5, 20}};
  const double area = signed_area(shape);
  for (int trial = 0; trial < 20; ++trial) {
    const Vec3 d(g(rng), g(rng), g(rng)), n(g(rng), g(rng), g(rng)), o(g(rng), g(rng), g(rng));
    const AssemblyView view = assembly_view(d);
    const SlicePlane plane = SlicePlane::through(10 * o, n);
    Polygon2 projected;
    for (const Vec2& p : shape) projected.push_back(project_view(view, plane.to_3d(p)));
    EXPECT_NEAR(std::abs(signed_area(projected)) / area, std::abs(n.normalized().dot(view.toward_viewer)),
                1e-9);
  }
}

TEST(AssemblyView, SvgPathAreasFollowTheCosineOfTheView) {
  // A square facing the viewer and a square tilted by 60° about the screen's right axis: in the
  // picture, their areas must be in the ratio cos 60° = 1/2 (the scale cancels out).
  const Vec3 d = Vec3(1, -1, 1).normalized();
  const AssemblyView view = assembly_view(d);
  const double tilt = std::numbers::pi / 3;
  const Vec3 tilted_normal = std::cos(tilt) * d + std::sin(tilt) * view.up;
  Waffle w;
  w.pieces.resize(2);
  w.steps.clear();
  w.pieces[0].plane = SlicePlane::through(Vec3::Zero(), d);
  w.pieces[1].plane = SlicePlane::through(Vec3(120, 0, 0), tilted_normal);
  for (AssemblyPieceView& p : w.pieces) p.region = {rect(-30, -30, 30, 30)};
  w.pieces[0].name = "front";
  w.pieces[1].name = "tilted";
  w.steps.push_back({0, Vec3::Zero(), {}, ""});
  w.steps.push_back({1, Vec3(0, 0, -1), {"front"}, ""});
  AssemblyHtmlOptions options;
  options.toward_viewer = d;
  const Written out = write(w, "Projection", options);
  ASSERT_EQ(out.svgs.size(), 3u);
  const std::vector<std::string> paths = piece_paths(out.svgs.back());
  ASSERT_EQ(paths.size(), 2u);
  std::vector<double> areas;
  for (const std::string& d_attr : paths) {
    const std::vector<Polygon2> rings = rings_of(d_attr);
    ASSERT_EQ(rings.size(), 1u);
    ASSERT_EQ(rings[0].size(), 4u);
    areas.push_back(std::abs(signed_area(rings[0])));
  }
  // Painter's order puts the nearer centroid last; the tilted square is the smaller one.
  const double ratio = std::min(areas[0], areas[1]) / std::max(areas[0], areas[1]);
  EXPECT_NEAR(ratio, std::cos(tilt), 2e-3);  // 0.1 px rounding on a ~200 px square
  // The facing square keeps its shape: a square of side 60 mm × scale, so the scale is 480 px
  // wide over the picture's extent (checked loosely: every side equal within rounding).
  const std::vector<Polygon2> front = rings_of(paths[areas[0] > areas[1] ? 0 : 1]);
  for (size_t e = 0; e < 4; ++e)
    EXPECT_NEAR((front[0][e] - front[0][(e + 1) % 4]).norm(), std::sqrt(std::max(areas[0], areas[1])), 0.2);
}

TEST(AssemblyView, AutomaticViewPicksTheOctantFacingTheLargestPiece) {
  Waffle w;
  // Tilted planes so that another octant than the first candidate wins by far.
  const Vec3 n = Vec3(-1, 1, 1).normalized();
  for (AssemblyPieceView& p : w.pieces) p.plane = SlicePlane::through(p.plane.origin, n);
  EXPECT_NEAR((choose_assembly_view(w.pieces).toward_viewer - n).norm(), 0, 1e-12);
  // The plain waffle: every octant sees it alike, the first candidate wins.
  EXPECT_NEAR((choose_assembly_view(Waffle().pieces).toward_viewer - Vec3(1, -1, 1).normalized()).norm(), 0,
              1e-12);
}

TEST(AssemblyHtml, DenseRingsAreSimplifiedToHalfAPixel) {
  Waffle w;
  Polygon2 circle;
  const int n = 20000;
  for (int k = 0; k < n; ++k)
    circle.emplace_back(-15 + 10 * std::cos(2 * std::numbers::pi * k / n), 15 + 10 * std::sin(2 * std::numbers::pi * k / n));
  w.pieces[1].region = polygon_difference(w.pieces[1].region, {circle});  // a dense round hole
  const Written out = write(w);
  const std::vector<std::string> paths = piece_paths(out.svgs.back());
  size_t vertices = 0;
  double min_gap = INFINITY;
  for (const std::string& d : paths)
    for (const Polygon2& ring : rings_of(d)) {
      vertices += ring.size();
      for (size_t e = 0; e + 1 < ring.size(); ++e)
        min_gap = std::min(min_gap, (ring[e + 1] - ring[e]).norm());
    }
  // The hole's perimeter is at most 2π·10 mm × (≈ 3 px per mm) ≈ 200 px: ≤ ~400 of its vertices kept.
  EXPECT_GT(vertices, 100u);
  EXPECT_LT(vertices, 600u);
  EXPECT_GE(min_gap, 0.5 - 0.15);  // 0.1 px rounding of both ends
  EXPECT_LT(out.html.size(), 200000u);
}

TEST(AssemblyHtml, BadStepsAndUnwritablePathsThrow) {
  Waffle w;
  const std::string dir = testing::temp_dir();
  w.steps[2].piece = 6;
  EXPECT_THROW(write_assembly_html(dir + "/a.html", w.pieces, w.steps, "t"), InputError);
  w.steps[2].piece = 2;
  w.steps[3].direction = Vec3(NAN, 0, 0);
  EXPECT_THROW(write_assembly_html(dir + "/a.html", w.pieces, w.steps, "t"), InputError);
  w.steps[3].direction = Vec3(0, 0, -1);
  try {
    write_assembly_html(dir + "/missing/a.html", w.pieces, w.steps, "t");
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(dir + "/missing/a.html: cannot write"), std::string::npos)
        << e.what();
  }
  AssemblyHtmlOptions bad;
  bad.size_px = 10;
  EXPECT_THROW(write_assembly_html(dir + "/a.html", w.pieces, w.steps, "t", bad), InputError);
  // No steps: still a page with the finished structure.
  write_assembly_html(dir + "/empty.html", w.pieces, {}, "t");
  EXPECT_EQ(count(read_text(dir + "/empty.html"), "<svg"), 1u);
}

}  // namespace
}  // namespace fabkit::joinery
