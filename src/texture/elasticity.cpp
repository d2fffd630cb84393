#include "texture/elasticity.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <string>

#include "core/error.h"

namespace fabkit::texture {
namespace {

void check_young_poisson(double youngs_modulus, double poisson_ratio) {
  if (!(youngs_modulus > 0.0) || !std::isfinite(youngs_modulus))
    throw InputError("Young's modulus must be a positive number (MPa), got " +
                     std::to_string(youngs_modulus));
  // ν → 0.5 makes λ and K infinite, ν ≤ −1 makes G non-positive: the stiffness is then not
  // positive definite.
  if (!(poisson_ratio > -1.0 && poisson_ratio < 0.5))
    throw InputError("Poisson's ratio must lie in (-1, 0.5), got " + std::to_string(poisson_ratio));
}

double max_abs(const Matrix6d& c) { return c.cwiseAbs().maxCoeff(); }

double spread(double a, double b, double c) { return std::max({a, b, c}) - std::min({a, b, c}); }

}  // namespace

Lame lame_from_young_poisson(double youngs_modulus, double poisson_ratio) {
  check_young_poisson(youngs_modulus, poisson_ratio);
  const double e = youngs_modulus, nu = poisson_ratio;
  return {e * nu / ((1.0 + nu) * (1.0 - 2.0 * nu)), e / (2.0 * (1.0 + nu))};
}

YoungPoisson young_poisson_from_lame(double lambda, double mu) {
  // μ > 0 and K = λ + 2μ/3 > 0 are exactly the conditions for a positive definite stiffness.
  if (!(mu > 0.0) || !(3.0 * lambda + 2.0 * mu > 0.0))
    throw InputError("Lamé parameters need mu > 0 and 3 lambda + 2 mu > 0, got lambda = " +
                     std::to_string(lambda) + ", mu = " + std::to_string(mu));
  return {mu * (3.0 * lambda + 2.0 * mu) / (lambda + mu), lambda / (2.0 * (lambda + mu))};
}

double bulk_modulus(double youngs_modulus, double poisson_ratio) {
  check_young_poisson(youngs_modulus, poisson_ratio);
  return youngs_modulus / (3.0 * (1.0 - 2.0 * poisson_ratio));
}

double shear_modulus(double youngs_modulus, double poisson_ratio) {
  check_young_poisson(youngs_modulus, poisson_ratio);
  return youngs_modulus / (2.0 * (1.0 + poisson_ratio));
}

Matrix6d isotropic_stiffness(double youngs_modulus, double poisson_ratio) {
  const Lame l = lame_from_young_poisson(youngs_modulus, poisson_ratio);
  Matrix6d c = Matrix6d::Zero();
  c.topLeftCorner<3, 3>().setConstant(l.lambda);
  for (int i = 0; i < 3; ++i) {
    c(i, i) = l.lambda + 2.0 * l.mu;
    c(3 + i, 3 + i) = l.mu;  // engineering shear: τ = G γ
  }
  return c;
}

Matrix6d compliance(const Matrix6d& stiffness) {
  const Eigen::FullPivLU<Matrix6d> lu(stiffness);
  const double scale = max_abs(stiffness);
  if (!(scale > 0.0) || lu.rank() < 6 || lu.matrixLU().diagonal().cwiseAbs().minCoeff() <= 1e-14 * scale)
    throw InputError(
        "stiffness matrix is singular: the structure has no compliance tensor "
        "(it is free to deform in some mode)");
  return lu.inverse();
}

EngineeringConstants engineering_constants(const Matrix6d& s) {
  EngineeringConstants out;
  for (int i = 0; i < 6; ++i)
    if (!(s(i, i) > 0.0))
      throw InputError("compliance matrix has a non-positive diagonal entry S" + std::to_string(i + 1) +
                       std::to_string(i + 1));
  for (int i = 0; i < 3; ++i) {
    out.youngs_modulus[i] = 1.0 / s(i, i);
    out.shear_modulus[i] = 1.0 / s(3 + i, 3 + i);
    for (int j = 0; j < 3; ++j)
      if (j != i) out.poisson_ratio(i, j) = -s(i, j) / s(i, i);
  }
  return out;
}

double cubic_anisotropy(double youngs_modulus, double poisson_ratio, double shear_modulus) {
  return 2.0 * (1.0 + poisson_ratio) * shear_modulus / youngs_modulus;  // eq. 5.2
}

double cubic_anisotropy(const Matrix6d& stiffness) {
  const EngineeringConstants k = engineering_constants(compliance(stiffness));
  const double e = k.youngs_modulus.mean();
  const double g = k.shear_modulus.mean();
  const double nu = k.poisson_ratio.sum() / 6.0;  // mean of the 6 off-diagonal ν_ij
  return cubic_anisotropy(e, nu, g);
}

ModulusEstimates modulus_estimates(const Matrix6d& c) {
  ModulusEstimates m;
  const double c_diag = c(0, 0) + c(1, 1) + c(2, 2);
  const double c_off = c(0, 1) + c(1, 2) + c(0, 2);
  const double c_shear = c(3, 3) + c(4, 4) + c(5, 5);
  m.bulk_voigt = (c_diag + 2.0 * c_off) / 9.0;
  m.shear_voigt = (c_diag - c_off + 3.0 * c_shear) / 15.0;
  const Eigen::FullPivLU<Matrix6d> lu(c);
  const double scale = max_abs(c);
  if (scale > 0.0 && lu.rank() == 6 && lu.matrixLU().diagonal().cwiseAbs().minCoeff() > 1e-14 * scale) {
    const Matrix6d s = lu.inverse();
    const double s_diag = s(0, 0) + s(1, 1) + s(2, 2);
    const double s_off = s(0, 1) + s(1, 2) + s(0, 2);
    const double s_shear = s(3, 3) + s(4, 4) + s(5, 5);
    m.bulk_reuss = 1.0 / (s_diag + 2.0 * s_off);
    m.shear_reuss = 15.0 / (4.0 * s_diag - 4.0 * s_off + 3.0 * s_shear);
  }
  m.bulk_hill = 0.5 * (m.bulk_voigt + m.bulk_reuss);
  m.shear_hill = 0.5 * (m.shear_voigt + m.shear_reuss);
  return m;
}

HashinShtrikmanBounds hashin_shtrikman_upper_porous(double bulk, double shear, double solid_fraction) {
  if (!(bulk > 0.0) || !(shear > 0.0))
    throw InputError("Hashin-Shtrikman bounds need a solid with positive bulk and shear moduli");
  if (!(solid_fraction >= 0.0 && solid_fraction <= 1.0))
    throw InputError("solid volume fraction must lie in [0, 1], got " + std::to_string(solid_fraction));
  const double k = bulk, g = shear, f = solid_fraction;
  // Hashin & Shtrikman 1963 upper bounds, phase 1 = solid (fraction f), phase 2 = void:
  //   K+ = K + (1−f)/(−1/K + 3f/(3K+4G)). Over the common denominator K(3K+4G) the bracket is
  //   −(3K(1−f) + 4G)/(K(3K+4G)), so K+ = K[1 − (1−f)(3K+4G)/(3K(1−f)+4G)] = 4fKG/(3K(1−f)+4G).
  //   G+ = G + (1−f)/(−1/G + 6f(K+2G)/(5G(3K+4G))). The bracket is [6f(K+2G) − 5(3K+4G)]/(5G(3K+4G)),
  //   so G+ = G[6f(K+2G) − 5f(3K+4G)]/[6f(K+2G) − 5(3K+4G)] = fG(9K+8G)/(15K+20G − 6f(K+2G)),
  //   and 15K+20G − 6f(K+2G) = 9K+8G + 6(1−f)(K+2G).
  HashinShtrikmanBounds b;
  b.bulk = 4.0 * f * k * g / (3.0 * k * (1.0 - f) + 4.0 * g);
  b.shear = f * g * (9.0 * k + 8.0 * g) / (9.0 * k + 8.0 * g + 6.0 * (1.0 - f) * (k + 2.0 * g));
  return b;
}

bool is_symmetric_positive_definite(const Matrix6d& c, double relative_tolerance) {
  const double scale = max_abs(c);
  if (!(scale > 0.0) || !c.allFinite()) return false;
  if ((c - c.transpose()).cwiseAbs().maxCoeff() > relative_tolerance * scale) return false;
  const Eigen::SelfAdjointEigenSolver<Matrix6d> eig(0.5 * (c + c.transpose()), Eigen::EigenvaluesOnly);
  const auto& ev = eig.eigenvalues();  // ascending
  return ev[5] > 0.0 && ev[0] > relative_tolerance * ev[5];
}

double cubic_symmetry_error(const Matrix6d& c) {
  const double scale = max_abs(c);
  if (!(scale > 0.0)) return 0.0;
  double err = std::max({spread(c(0, 0), c(1, 1), c(2, 2)), spread(c(0, 1), c(0, 2), c(1, 2)),
                         spread(c(1, 0), c(2, 0), c(2, 1)), spread(c(3, 3), c(4, 4), c(5, 5))});
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) {
      const bool normal_block = i < 3 && j < 3;
      if (!normal_block && i != j) err = std::max(err, std::abs(c(i, j)));
    }
  return err / scale;
}

}  // namespace fabkit::texture
