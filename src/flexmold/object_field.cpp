#include "flexmold/object_field.h"

namespace fabkit::flexmold {


std::array<double, 3> barycentric(const Vec3& q, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 v0 = b - a, v1 = c - a, v2 = q - a;
  const double d00 = v0.dot(v0), d01 = v0.dot(v1), d11 = v1.dot(v1);
  const double d20 = v2.dot(v0), d21 = v2.dot(v1);
  const double denom = d00 * d11 - d01 * d01;
  if (!(denom > 0)) return {1.0 / 3, 1.0 / 3, 1.0 / 3};
  const double beta = (d11 * d20 - d01 * d21) / denom;
  const double gamma = (d00 * d21 - d01 * d20) / denom;
  return {1 - beta - gamma, beta, gamma};
}

}  // namespace fabkit::flexmold
