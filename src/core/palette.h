// The colours of fabkit's previews (structure.glb, preview.glb, assembly.html): one palette for
// telling parts apart and one heat map for a scalar, so every pipeline draws alike.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

namespace fabkit {

//! A colour for a part: the cosine palette 0.5 + 0.5·cos(2π(h + φ)) with phases 0, 0.33, 0.67 for
//! red, green and blue, at hue h (parts k of n take h = k/n, or k mod 12 / 12 for many).
inline Eigen::Vector3f hue_color(float hue) {
  return {0.5f + 0.5f * std::cos(6.2832f * hue), 0.5f + 0.5f * std::cos(6.2832f * (hue + 0.33f)),
          0.5f + 0.5f * std::cos(6.2832f * (hue + 0.67f))};
}

//! A heat map for t in [0, 1] (clamped): blue at 0, green at 0.5, red at 1.
inline Eigen::Vector3f heat_color(double t) {
  t = std::clamp(t, 0.0, 1.0);
  return {static_cast<float>(std::clamp(2 * t - 0.5, 0.0, 1.0)), static_cast<float>(1 - std::abs(2 * t - 1)),
          static_cast<float>(std::clamp(1.5 - 2 * t, 0.0, 1.0))};
}

}  // namespace fabkit
