// Small pieces of the SVG plots of the texture commands (convergence.svg, coverage.svg): number
// formatting, a panel's data-to-pixel map and its frame with title, axis labels and range ends.
#pragma once

#include <cstdio>
#include <string>

namespace fabkit::texture::svg {

inline std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

struct Panel {
  double x0, y0, w, h;           // pixels
  double u0, u1, v0, v1;         // data ranges
  double px(double u) const { return x0 + (u - u0) / (u1 - u0) * w; }
  double py(double v) const { return y0 + h - (v - v0) / (v1 - v0) * h; }
};

inline std::string frame(const Panel& p, const std::string& title, const std::string& xlabel, const std::string& ylabel,
                  const std::string& u0, const std::string& u1, const std::string& v0, const std::string& v1) {
  std::string s = "<rect x='" + num(p.x0) + "' y='" + num(p.y0) + "' width='" + num(p.w) + "' height='" + num(p.h) +
                  "' fill='none' stroke='#888'/>\n";
  s += "<text x='" + num(p.x0 + p.w / 2) + "' y='" + num(p.y0 - 10) + "' text-anchor='middle'>" + title + "</text>\n";
  s += "<text x='" + num(p.x0 + p.w / 2) + "' y='" + num(p.y0 + p.h + 32) + "' text-anchor='middle'>" + xlabel +
       "</text>\n";
  s += "<text x='" + num(p.x0 - 40) + "' y='" + num(p.y0 + p.h / 2) + "' text-anchor='middle' transform='rotate(-90 " +
       num(p.x0 - 40) + " " + num(p.y0 + p.h / 2) + ")'>" + ylabel + "</text>\n";
  s += "<text x='" + num(p.x0) + "' y='" + num(p.y0 + p.h + 16) + "' text-anchor='start'>" + u0 + "</text>\n";
  s += "<text x='" + num(p.x0 + p.w) + "' y='" + num(p.y0 + p.h + 16) + "' text-anchor='end'>" + u1 + "</text>\n";
  s += "<text x='" + num(p.x0 - 4) + "' y='" + num(p.y0 + p.h) + "' text-anchor='end'>" + v0 + "</text>\n";
  s += "<text x='" + num(p.x0 - 4) + "' y='" + num(p.y0 + 10) + "' text-anchor='end'>" + v1 + "</text>\n";
  return s;
}

}  // namespace fabkit::texture::svg
