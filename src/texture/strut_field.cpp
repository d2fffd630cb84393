#include "texture/strut_field.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace fabkit::texture {

namespace {

// Radius of every node (kNodes) or edge (kEdges) end, in cell units.
std::array<double, 2> edge_radii(const WireNetwork& wire, int e, double to_units) {
  if (wire.thickness_on == ThicknessOn::kNodes)
    return {0.5 * wire.thickness_mm[wire.edges[e][0]] * to_units, 0.5 * wire.thickness_mm[wire.edges[e][1]] * to_units};
  const double r = 0.5 * wire.thickness_mm[e] * to_units;
  return {r, r};
}

}  // namespace

double round_cone_distance(const Vec3& p, const Strut& s) {
  // In the half-plane (u along the axis from a, v ≥ 0 the distance from it), the hull of the two
  // circles is bounded by the common tangent with unit normal n = (sin α, cos α),
  // sin α = (ra − rb)/L. Along the tangent direction (cos α, −sin α) the tangent points sit at
  // 0 (on circle a) and L cos α (on circle b); before and after them the nearest boundary point
  // is on a sphere.
  const Vec3 d = s.b - s.a;
  const double length = d.norm();
  const Vec3 pa = p - s.a;
  if (!(length > 1e-12) || std::abs(s.ra - s.rb) >= length)
    return std::min(pa.norm() - s.ra, (p - s.b).norm() - s.rb);
  const Vec3 e = d / length;
  const double u = pa.dot(e);
  const double v = (pa - u * e).norm();
  const double sin_a = (s.ra - s.rb) / length;
  const double cos_a = std::sqrt(std::max(0.0, 1.0 - sin_a * sin_a));
  const double t = u * cos_a - v * sin_a;
  if (t < 0) return pa.norm() - s.ra;
  if (t > length * cos_a) return (p - s.b).norm() - s.rb;
  return u * sin_a + v * cos_a - s.ra;
}

RoundConeGradient round_cone_gradient(const Vec3& p, const Strut& s) {
  // The same regions as round_cone_distance: sphere a (λ = 0), sphere b (λ = 1), or the tangent
  // cone, where the tangent point of the sphere λ runs linearly from 0 to L cos α along the
  // tangent, so λ = t / (L cos α).
  const auto sphere = [&](const Vec3& c, double r, double lambda) {
    const Vec3 q = p - c;
    const double n = q.norm();
    return RoundConeGradient{n - r, lambda, n > 0 ? Vec3(q / n) : Vec3(Vec3::UnitX())};
  };
  const Vec3 d = s.b - s.a;
  const double length = d.norm();
  const Vec3 pa = p - s.a;
  if (!(length > 1e-12) || std::abs(s.ra - s.rb) >= length) {
    const RoundConeGradient ga = sphere(s.a, s.ra, 0.0), gb = sphere(s.b, s.rb, 1.0);
    return gb.distance < ga.distance ? gb : ga;
  }
  const Vec3 e = d / length;
  const double u = pa.dot(e);
  const Vec3 radial = pa - u * e;
  const double v = radial.norm();
  const double sin_a = (s.ra - s.rb) / length;
  const double cos_a = std::sqrt(std::max(0.0, 1.0 - sin_a * sin_a));
  const double t = u * cos_a - v * sin_a;
  if (t < 0) return sphere(s.a, s.ra, 0.0);
  if (t > length * cos_a) return sphere(s.b, s.rb, 1.0);
  // On the axis (deep inside) any direction across it is a gradient.
  Vec3 across = v > 1e-15 ? Vec3(radial / v) : Vec3(e.unitOrthogonal());
  return {u * sin_a + v * cos_a - s.ra, t / (length * cos_a), sin_a * e + cos_a * across};
}

std::vector<Strut> wire_struts(const WireNetwork& wire, std::vector<int>* edge_of) {
  const size_t expected = wire.thickness_on == ThicknessOn::kNodes ? wire.positions.size() : wire.edges.size();
  if (wire.thickness_mm.size() != expected) throw InputError("wire network has no thicknesses");
  if (!(wire.cell_size_mm > 0)) throw InputError("wire network has no cell size");
  const double to_units = 2.0 / wire.cell_size_mm;
  std::vector<Strut> out;
  if (edge_of) edge_of->clear();
  for (int e = 0; e < static_cast<int>(wire.edges.size()); ++e) {
    const auto r = edge_radii(wire, e, to_units);
    const Strut base{wire.positions[wire.edges[e][0]], wire.positions[wire.edges[e][1]], r[0], r[1]};
    const double grow = std::max(r[0], r[1]);
    for (int i = -1; i <= 1; ++i)
      for (int j = -1; j <= 1; ++j)
        for (int k = -1; k <= 1; ++k) {
          const Vec3 t(2.0 * i, 2.0 * j, 2.0 * k);
          Strut s{base.a + t, base.b + t, base.ra, base.rb};
          const Vec3 lo = s.a.cwiseMin(s.b).array() - grow, hi = s.a.cwiseMax(s.b).array() + grow;
          if ((lo.array() < 1.0).all() && (hi.array() > -1.0).all()) {
            out.push_back(s);
            if (edge_of) edge_of->push_back(e);
          }
        }
  }
  return out;
}

}  // namespace fabkit::texture
