#include "texture/library_svg.h"

#include <algorithm>
#include <cmath>

#include "core/palette.h"
#include "texture/library.h"
#include "texture/svg_plot.h"

namespace fabkit::texture {

using namespace svg;

namespace {

std::string rgb(const Eigen::Vector3f& c) {
  char b[32];
  std::snprintf(b, sizeof b, "#%02x%02x%02x", static_cast<int>(255 * c[0]), static_cast<int>(255 * c[1]),
                static_cast<int>(255 * c[2]));
  return b;
}

}  // namespace

std::string coverage_svg(const Library& lib) {
  double e0 = 1e9, e1 = -1e9, n0 = 1e9, n1 = -1e9;
  auto grow = [&](double le, double nu) {
    e0 = std::min(e0, le), e1 = std::max(e1, le), n0 = std::min(n0, nu), n1 = std::max(n1, nu);
  };
  for (const TopologyCoverage& c : lib.coverage)
    for (const EnuPoint& p : c.points) grow(p[0], p[1]);
  for (const LibraryEntry& e : lib.entries) grow(std::log10(e.E), e.nu);
  if (e0 > e1) e0 = -1, e1 = 1, n0 = -0.5, n1 = 0.5;
  e0 = std::floor(e0), e1 = std::ceil(e1);
  n0 = std::floor(n0 * 10 - 0.5) / 10, n1 = std::ceil(n1 * 10 + 0.5) / 10;
  const Panel p{80, 40, 560, 380, e0, e1, n0, n1};
  std::string s =
      "<svg xmlns='http://www.w3.org/2000/svg' width='860' height='480' font-family='sans-serif' font-size='12'>\n"
      "<rect width='860' height='480' fill='white'/>\n";
  s += frame(p, "coverage of the library in (E, ν)", "E (MPa, log scale)", "ν", num(std::pow(10, e0)),
             num(std::pow(10, e1)), num(n0), num(n1));
  for (int d = static_cast<int>(e0) + 1; d < static_cast<int>(e1); ++d)
    s += "<line x1='" + num(p.px(d)) + "' y1='" + num(p.y0) + "' x2='" + num(p.px(d)) + "' y2='" + num(p.y0 + p.h) +
         "' stroke='#ddd'/>\n<text x='" + num(p.px(d)) + "' y='" + num(p.y0 + p.h + 16) + "' text-anchor='middle'>" +
         num(std::pow(10, d)) + "</text>\n";
  const int n = static_cast<int>(lib.coverage.size());
  for (int k = 0; k < n; ++k) {
    const TopologyCoverage& c = lib.coverage[k];
    const std::string col = rgb(hue_color(static_cast<float>(k) / std::max(n, 1)));
    if (c.hull.size() >= 3) {
      std::string pts;
      for (const EnuPoint& q : c.hull) pts += num(p.px(q[0])) + "," + num(p.py(q[1])) + " ";
      s += "<polygon points='" + pts + "' fill='" + col + "' fill-opacity='0.3' stroke='" + col + "'/>\n";
    }
    for (const EnuPoint& q : c.points)
      s += "<circle cx='" + num(p.px(q[0])) + "' cy='" + num(p.py(q[1])) + "' r='2' fill='" + col + "'/>\n";
    s += "<rect x='660' y='" + num(50 + 20 * k) + "' width='12' height='12' fill='" + col + "'/><text x='680' y='" +
         num(60 + 20 * k) + "'>topology " + std::to_string(c.topology) + "</text>\n";
  }
  for (const LibraryEntry& e : lib.entries)
    s += "<circle cx='" + num(p.px(std::log10(e.E))) + "' cy='" + num(p.py(e.nu)) + "' r='3' fill='black'/>\n";
  s += "<circle cx='666' cy='" + num(56 + 20 * n) + "' r='3' fill='black'/><text x='680' y='" + num(60 + 20 * n) +
       "'>entries (" + std::to_string(lib.entries.size()) + ")</text>\n";
  return s + "</svg>\n";
}

}  // namespace fabkit::texture
