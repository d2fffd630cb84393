#include "texture/elasticity.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>

#include "core/error.h"

namespace fabkit::texture {
namespace {

double rel_error(const Matrix6d& a, const Matrix6d& b) {
  return (a - b).cwiseAbs().maxCoeff() / b.cwiseAbs().maxCoeff();
}

TEST(Elasticity, IsotropicStiffnessHasTheLameEntriesAndShearModulusAsC44) {
  const double e = 200.0, nu = 0.35;
  const Matrix6d c = isotropic_stiffness(e, nu);
  const double lambda = e * nu / ((1 + nu) * (1 - 2 * nu)), mu = e / (2 * (1 + nu));
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(c(i, i), lambda + 2 * mu, 1e-12 * e);
    EXPECT_NEAR(c(3 + i, 3 + i), mu, 1e-12 * e);  // engineering shear: C44 = G
    for (int j = 0; j < 3; ++j) {
      if (i == j) continue;
      EXPECT_NEAR(c(i, j), lambda, 1e-12 * e);
    }
  }
  const double normal_shear_coupling =
      c.topRightCorner(3, 3).cwiseAbs().sum() + c.bottomLeftCorner(3, 3).cwiseAbs().sum();
  EXPECT_EQ(normal_shear_coupling, 0.0);
  EXPECT_NEAR(mu, shear_modulus(e, nu), 1e-12);
  EXPECT_NEAR(lambda + 2 * mu / 3, bulk_modulus(e, nu), 1e-12);
}

TEST(Elasticity, ComplianceOfIsotropicMaterialIsThesisEq5_1) {
  const double e = 200.0, nu = 0.35;
  Matrix6d s_expected = Matrix6d::Zero();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) s_expected(i, j) = (i == j ? 1.0 : -nu) / e;
    s_expected(3 + i, 3 + i) = 2 * (1 + nu) / e;
  }
  EXPECT_LT(rel_error(compliance(isotropic_stiffness(e, nu)), s_expected), 1e-13);
}

TEST(Elasticity, LameRoundTripAndThePublishedDongExampleMaterial) {
  const Lame l = lame_from_young_poisson(200.0, 0.3);
  EXPECT_NEAR(l.lambda, 115.3846153846, 1e-8);
  EXPECT_NEAR(l.mu, 76.9230769231, 1e-8);
  const YoungPoisson back = young_poisson_from_lame(l.lambda, l.mu);
  EXPECT_NEAR(back.youngs_modulus, 200.0, 1e-10);
  EXPECT_NEAR(back.poisson_ratio, 0.3, 1e-14);
  // Dong et al. 2019 use λ = 115.4, μ = 79.6 and call it "E = 200, ν = 0.3"; it is not quite:
  // μ(3λ+2μ)/(λ+μ) = 206.31 and λ/(2(λ+μ)) = 0.2959.
  const YoungPoisson dong = young_poisson_from_lame(115.4, 79.6);
  EXPECT_NEAR(dong.youngs_modulus, 79.6 * (3 * 115.4 + 2 * 79.6) / (115.4 + 79.6), 1e-10);
  EXPECT_NEAR(dong.youngs_modulus, 206.307, 0.001);
  EXPECT_NEAR(dong.poisson_ratio, 0.29590, 1e-5);
}

TEST(Elasticity, EngineeringConstantsOfAnOrthotropicCompliance) {
  // Build S from chosen constants (S_ij = −ν_ij/E_i, symmetric ⇒ ν_ij/E_i = ν_ji/E_j) and read back.
  const Eigen::Vector3d e(100.0, 50.0, 20.0), g(7.0, 9.0, 11.0);
  const double nu_xy = 0.3, nu_xz = 0.2, nu_yz = 0.4;
  Matrix6d s = Matrix6d::Zero();
  for (int i = 0; i < 3; ++i) s(i, i) = 1.0 / e[i];
  s(0, 1) = s(1, 0) = -nu_xy / e[0];
  s(0, 2) = s(2, 0) = -nu_xz / e[0];
  s(1, 2) = s(2, 1) = -nu_yz / e[1];
  for (int i = 0; i < 3; ++i) s(3 + i, 3 + i) = 1.0 / g[i];
  const EngineeringConstants k = engineering_constants(s);
  EXPECT_LT((k.youngs_modulus - e).norm(), 1e-12);
  EXPECT_LT((k.shear_modulus - g).norm(), 1e-12);
  EXPECT_NEAR(k.poisson_ratio(0, 1), nu_xy, 1e-14);
  EXPECT_NEAR(k.poisson_ratio(1, 0), nu_xy * e[1] / e[0], 1e-14);  // reciprocity ν_yx = ν_xy E_y/E_x
  EXPECT_NEAR(k.poisson_ratio(1, 2), nu_yz, 1e-14);
  EXPECT_NEAR(k.poisson_ratio(2, 0), nu_xz * e[2] / e[0], 1e-14);
  // And through C: the same constants come back from compliance(C).
  const Matrix6d c = s.inverse();
  EXPECT_LT((engineering_constants(compliance(c)).youngs_modulus - e).norm(), 1e-9);
}

TEST(Elasticity, AnisotropyIsOneForIsotropicAndZenerRatioForCubic) {
  EXPECT_NEAR(cubic_anisotropy(isotropic_stiffness(200.0, 0.35)), 1.0, 1e-12);
  EXPECT_NEAR(cubic_anisotropy(200.0, 0.35, 200.0 / 2.7), 1.0, 1e-12);
  Matrix6d c = Matrix6d::Zero();  // copper-like cubic constants (GPa): Zener ratio 2·75.4/(168.4−121.4)
  c.topLeftCorner<3, 3>().setConstant(121.4);
  for (int i = 0; i < 3; ++i) {
    c(i, i) = 168.4;
    c(3 + i, 3 + i) = 75.4;
  }
  EXPECT_NEAR(cubic_anisotropy(c), 2 * 75.4 / (168.4 - 121.4), 1e-10);
  EXPECT_NEAR(cubic_symmetry_error(c), 0.0, 1e-15);
  EXPECT_TRUE(is_symmetric_positive_definite(c));
}

TEST(Elasticity, ModulusEstimatesAgreeForIsotropicAndBracketForAnisotropic) {
  const double e = 200.0, nu = 0.35;
  const ModulusEstimates iso = modulus_estimates(isotropic_stiffness(e, nu));
  for (double k : {iso.bulk_voigt, iso.bulk_reuss, iso.bulk_hill}) EXPECT_NEAR(k, bulk_modulus(e, nu), 1e-10);
  for (double g : {iso.shear_voigt, iso.shear_reuss, iso.shear_hill})
    EXPECT_NEAR(g, shear_modulus(e, nu), 1e-10);

  Matrix6d c = Matrix6d::Zero();  // the copper-like cubic tensor: K = (C11+2C12)/3 exactly
  c.topLeftCorner<3, 3>().setConstant(121.4);
  for (int i = 0; i < 3; ++i) {
    c(i, i) = 168.4;
    c(3 + i, 3 + i) = 75.4;
  }
  const ModulusEstimates cu = modulus_estimates(c);
  EXPECT_NEAR(cu.bulk_voigt, (168.4 + 2 * 121.4) / 3, 1e-10);
  EXPECT_NEAR(cu.bulk_reuss, (168.4 + 2 * 121.4) / 3, 1e-10);
  EXPECT_NEAR(cu.shear_voigt, (168.4 - 121.4 + 3 * 75.4) / 5, 1e-10);
  EXPECT_LT(cu.shear_reuss, cu.shear_hill);
  EXPECT_LT(cu.shear_hill, cu.shear_voigt);
  // Reuss shear of a cubic crystal: 5/(4/(C11−C12) + 3/C44).
  EXPECT_NEAR(cu.shear_reuss, 5.0 / (4.0 / (168.4 - 121.4) + 3.0 / 75.4), 1e-10);
}

// The two-phase Hashin–Shtrikman upper bounds in their textbook form (phase 1 the stiffer one),
// evaluated with a nearly-void second phase: an independent check of the simplified porous forms.
TEST(Elasticity, HashinShtrikmanPorousBoundsMatchTheTwoPhaseFormulas) {
  const double k1 = bulk_modulus(200.0, 0.35), g1 = shear_modulus(200.0, 0.35);
  const double k2 = 1e-9, g2 = 1e-9;
  for (double f : {0.05, 0.2, 0.5, 0.85}) {
    const double v2 = 1.0 - f;
    const double k_hs = k1 + v2 / (1.0 / (k2 - k1) + 3.0 * f / (3.0 * k1 + 4.0 * g1));
    const double g_hs =
        g1 + v2 / (1.0 / (g2 - g1) + 6.0 * f * (k1 + 2.0 * g1) / (5.0 * g1 * (3.0 * k1 + 4.0 * g1)));
    const HashinShtrikmanBounds b = hashin_shtrikman_upper_porous(k1, g1, f);
    EXPECT_NEAR(b.bulk, k_hs, 1e-7 * k1) << f;
    EXPECT_NEAR(b.shear, g_hs, 1e-7 * g1) << f;
    EXPECT_LT(b.bulk, f * k1);  // below the Voigt (rule of mixtures) bound
    EXPECT_LT(b.shear, f * g1);
  }
  const HashinShtrikmanBounds full = hashin_shtrikman_upper_porous(k1, g1, 1.0);
  EXPECT_NEAR(full.bulk, k1, 1e-12 * k1);
  EXPECT_NEAR(full.shear, g1, 1e-12 * g1);
  const HashinShtrikmanBounds none = hashin_shtrikman_upper_porous(k1, g1, 0.0);
  EXPECT_EQ(none.bulk, 0.0);
  EXPECT_EQ(none.shear, 0.0);
  EXPECT_THROW(hashin_shtrikman_upper_porous(k1, g1, 1.5), InputError);
}

TEST(Elasticity, PositiveDefinitenessAndCubicChecks) {
  Matrix6d c = isotropic_stiffness(200.0, 0.35);
  EXPECT_TRUE(is_symmetric_positive_definite(c));
  EXPECT_NEAR(cubic_symmetry_error(c), 0.0, 1e-15);
  Matrix6d asym = c;
  asym(0, 4) = 1.0;  // not symmetric, not cubic
  EXPECT_FALSE(is_symmetric_positive_definite(asym));
  EXPECT_NEAR(cubic_symmetry_error(asym), 1.0 / c(0, 0), 1e-12);
  Matrix6d singular = c;
  singular(5, 5) = 0.0;  // a free shear mode
  EXPECT_FALSE(is_symmetric_positive_definite(singular));
  EXPECT_THROW(compliance(singular), InputError);
  Matrix6d tetragonal = c;
  tetragonal(2, 2) *= 1.1;
  EXPECT_NEAR(cubic_symmetry_error(tetragonal), 0.1 * c(0, 0) / tetragonal(2, 2), 1e-12);
}

TEST(Elasticity, RejectsNonPhysicalConstants) {
  EXPECT_THROW(isotropic_stiffness(-1.0, 0.3), InputError);
  EXPECT_THROW(isotropic_stiffness(200.0, 0.5), InputError);
  EXPECT_THROW(isotropic_stiffness(200.0, -1.0), InputError);
  EXPECT_THROW(young_poisson_from_lame(100.0, 0.0), InputError);
  EXPECT_NO_THROW(isotropic_stiffness(200.0, -0.9));  // auxetic is fine
}

}  // namespace
}  // namespace fabkit::texture
