// The bars of an inflated wire network (thesis §5.4): every bar the convex hull of the spheres at
// its ends (a round cone), and the signed distance to all of them, binned on a grid for the mesher
// (texture/cell_mesh.h).
#pragma once

#include <vector>

#include "core/mesh.h"
#include "texture/pattern.h"

namespace fabkit::texture {

//! A bar: the convex hull of the spheres (a, ra) and (b, rb). Cell units.
struct Strut {
  Vec3 a, b;
  double ra = 0.0, rb = 0.0;
};

//! Signed distance from p to a round cone (negative inside; exact outside, a lower bound on
//! the depth inside).
double round_cone_distance(const Vec3& p, const Strut& s);

//! The round cone is the union of the spheres of centre a + λ(b − a) and radius ra + λ(rb − ra),
//! λ ∈ [0, 1], and its distance is min over λ of |p − c(λ)| − r(λ). At the minimizing λ the
//! envelope theorem gives the distance's derivatives by the bar's data:
//!   ∂d/∂a = −(1 − λ) n,  ∂d/∂b = −λ n,  ∂d/∂ra = −(1 − λ),  ∂d/∂rb = −λ,  ∇_p d = n (|n| = 1).
struct RoundConeGradient {
  double distance = 0.0;  //!< round_cone_distance(p, s)
  double lambda = 0.0;    //!< the minimizing λ ∈ [0, 1]
  Vec3 normal = Vec3::Zero();  //!< unit ∇_p d (outward on the surface)
};
RoundConeGradient round_cone_gradient(const Vec3& p, const Strut& s);

//! The bars of a wire network in cell units (radius = thickness/2 scaled to cell units at the
//! network's cell_size_mm), with its periodic images that reach into the cell. InputError if
//! the network has no thicknesses. `edge_of`, when given, receives each bar's edge in `wire`.
std::vector<Strut> wire_struts(const WireNetwork& wire, std::vector<int>* edge_of = nullptr);

//! Bars binned on a grid over a box: a point's distance is the minimum over its bin's bars,
// capped at `cap`. A bar is in every bin its bounding box, grown by its radius and the cap,
// touches, so within `cap` of the surface the value is the exact distance (continuous).
class StrutField {
 public:
  StrutField(std::vector<Strut> struts, const Vec3& lo, const Vec3& hi, int bins, double cap)
      : struts_(std::move(struts)), lo_(lo), bins_(bins), cap_(cap) {
    cell_ = (hi - lo) / bins;
    lists_.resize(static_cast<size_t>(bins) * bins * bins);
    for (int s = 0; s < static_cast<int>(struts_.size()); ++s) {
      const Strut& st = struts_[s];
      const double grow = std::max(st.ra, st.rb) + cap;
      const Vec3 smin = st.a.cwiseMin(st.b).array() - grow;
      const Vec3 smax = st.a.cwiseMax(st.b).array() + grow;
      int b0[3], b1[3];
      bool empty = false;
      for (int k = 0; k < 3; ++k) {
        b0[k] = std::max(0, static_cast<int>(std::floor((smin[k] - lo_[k]) / cell_[k])));
        b1[k] = std::min(bins - 1, static_cast<int>(std::floor((smax[k] - lo_[k]) / cell_[k])));
        if (b0[k] > b1[k]) empty = true;
      }
      if (empty) continue;
      for (int i = b0[0]; i <= b1[0]; ++i)
        for (int j = b0[1]; j <= b1[1]; ++j)
          for (int k = b0[2]; k <= b1[2]; ++k) lists_[(static_cast<size_t>(i) * bins + j) * bins + k].push_back(s);
    }
  }

  double operator()(const Vec3& p) const {
    double d = cap_;
    for (int s : bin_of(p)) d = std::min(d, round_cone_distance(p, struts_[s]));
    return d;
  }

  //! The bar nearest to p (the minimum of the field), or −1 where the field is at its cap.
  int nearest(const Vec3& p) const {
    double d = cap_;
    int best = -1;
    for (int s : bin_of(p)) {
      const double ds = round_cone_distance(p, struts_[s]);
      if (ds < d) {
        d = ds;
        best = s;
      }
    }
    return best;
  }
  const std::vector<Strut>& struts() const { return struts_; }

 private:
  const std::vector<int>& bin_of(const Vec3& p) const {
    int b[3];
    for (int k = 0; k < 3; ++k)
      b[k] = std::clamp(static_cast<int>(std::floor((p[k] - lo_[k]) / cell_[k])), 0, bins_ - 1);
    return lists_[(static_cast<size_t>(b[0]) * bins_ + b[1]) * bins_ + b[2]];
  }

  std::vector<Strut> struts_;
  Vec3 lo_, cell_;
  int bins_;
  double cap_;
  std::vector<std::vector<int>> lists_;
};

}  // namespace fabkit::texture
