#include "texture/fit_svg.h"

#include "texture/svg_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace fabkit::texture {

using namespace svg;

std::string convergence_svg(const FitStats& stats, const FitIterate& target) {
  const std::vector<FitIterate>& h = stats.history;
  std::string s =
      "<svg xmlns='http://www.w3.org/2000/svg' width='760' height='340' font-family='sans-serif' font-size='12'>\n"
      "<rect width='760' height='340' fill='white'/>\n";
  if (h.empty()) return s + "</svg>\n";
  // Left: log10 J per accepted iterate.
  double j0 = 1e300, j1 = -1e300;
  for (const FitIterate& it : h) {
    const double l = std::log10(std::max(it.J, 1e-300));
    j0 = std::min(j0, l);
    j1 = std::max(j1, l);
  }
  if (j1 - j0 < 1e-9) j1 = j0 + 1;
  const int last = std::max(1, h.back().iteration);
  const Panel left{70, 40, 280, 240, 0, static_cast<double>(last), std::floor(j0), std::ceil(j1)};
  s += frame(left, "J = ½‖S − S*‖²", "iteration", "log10 J", "0", std::to_string(last), num(left.v0), num(left.v1));
  std::string pts;
  for (const FitIterate& it : h)
    pts += num(left.px(it.iteration)) + "," + num(left.py(std::log10(std::max(it.J, 1e-300)))) + " ";
  s += "<polyline points='" + pts + "' fill='none' stroke='#1f77b4' stroke-width='2'/>\n";
  for (const FitIterate& it : h)
    s += "<circle cx='" + num(left.px(it.iteration)) + "' cy='" + num(left.py(std::log10(std::max(it.J, 1e-300)))) +
         "' r='3' fill='#1f77b4'/>\n";
  // Right: the (log E, ν) path and the target.
  double e0 = std::log10(target.E), e1 = e0, n0 = target.nu, n1 = target.nu;
  for (const FitIterate& it : h) {
    e0 = std::min(e0, std::log10(it.E));
    e1 = std::max(e1, std::log10(it.E));
    n0 = std::min(n0, it.nu);
    n1 = std::max(n1, it.nu);
  }
  const double pe = std::max(0.05, 0.1 * (e1 - e0)), pn = std::max(0.02, 0.1 * (n1 - n0));
  const Panel right{450, 40, 280, 240, e0 - pe, e1 + pe, n0 - pn, n1 + pn};
  s += frame(right, "path in (E, ν)", "E (MPa, log scale)", "ν", num(std::pow(10, right.u0)), num(std::pow(10, right.u1)),
             num(right.v0), num(right.v1));
  pts.clear();
  for (const FitIterate& it : h) pts += num(right.px(std::log10(it.E))) + "," + num(right.py(it.nu)) + " ";
  s += "<polyline points='" + pts + "' fill='none' stroke='#1f77b4' stroke-width='2'/>\n";
  s += "<circle cx='" + num(right.px(std::log10(h.front().E))) + "' cy='" + num(right.py(h.front().nu)) +
       "' r='4' fill='#888'><title>start</title></circle>\n";
  s += "<circle cx='" + num(right.px(std::log10(h.back().E))) + "' cy='" + num(right.py(h.back().nu)) +
       "' r='4' fill='#1f77b4'><title>fitted</title></circle>\n";
  const double tx = right.px(std::log10(target.E)), ty = right.py(target.nu);
  s += "<path d='M" + num(tx - 6) + "," + num(ty - 6) + " L" + num(tx + 6) + "," + num(ty + 6) + " M" + num(tx - 6) +
       "," + num(ty + 6) + " L" + num(tx + 6) + "," + num(ty - 6) + "' stroke='#d62728' stroke-width='2'><title>target</title></path>\n";
  s += "<text x='740' y='334' text-anchor='end'>grey: start, blue: fitted, red ×: target (E " + num(target.E) +
       " MPa, ν " + num(target.nu) + ")</text>\n";
  return s + "</svg>\n";
}

}  // namespace fabkit::texture
