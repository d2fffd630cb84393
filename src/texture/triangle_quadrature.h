// Radon's 7-point rule on a triangle, exact for polynomials of degree 5 (Stroud, "Approximate
// Calculation of Multiple Integrals", 1971, T2:5-1). Weights sum to 1: multiply by the area.
#pragma once

#include <array>
#include <cmath>

namespace fabkit::texture {

struct TrianglePoint {
  std::array<double, 3> barycentric;
  double weight;
};

inline const std::array<TrianglePoint, 7>& triangle_rule_degree5() {
  static const std::array<TrianglePoint, 7> rule = [] {
    const double s = std::sqrt(15.0);
    const double a1 = (6.0 - s) / 21.0, a2 = (6.0 + s) / 21.0;
    const double w1 = (155.0 - s) / 1200.0, w2 = (155.0 + s) / 1200.0;
    return std::array<TrianglePoint, 7>{{{{1.0 / 3, 1.0 / 3, 1.0 / 3}, 9.0 / 40.0},
                                         {{a1, a1, 1 - 2 * a1}, w1},
                                         {{a1, 1 - 2 * a1, a1}, w1},
                                         {{1 - 2 * a1, a1, a1}, w1},
                                         {{a2, a2, 1 - 2 * a2}, w2},
                                         {{a2, 1 - 2 * a2, a2}, w2},
                                         {{1 - 2 * a2, a2, a2}, w2}}};
  }();
  return rule;
}

}  // namespace fabkit::texture
