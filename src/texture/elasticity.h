// Linear elasticity basics for elastic textures (thesis chapter 5): 6×6 Voigt stiffness and
// compliance matrices, Lamé/engineering constants, the cubic anisotropy measure of eq. 5.2,
// Voigt/Reuss/Hill moduli and the Hashin–Shtrikman upper bounds for a porous material.
//
// Voigt convention used everywhere in fabkit:
//   order xx, yy, zz, yz, zx, xy, with ENGINEERING shear strains γ_yz = 2ε_yz etc., so that
//   σ = C ε is a plain matrix product, the strain energy density is ½ εᵀ C ε, and
//   C44 = C_yzyz (the tensor component), which is the shear modulus G of an isotropic material.
//   Compliance S = C⁻¹ in the same convention has S44 = 1/G (thesis eq. 5.1).
// Units: moduli in MPa (any consistent unit works; nothing here assumes one).
#pragma once

#include <Eigen/Core>

namespace fabkit::texture {

using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

//! Lamé parameters (MPa).
struct Lame {
  double lambda = 0.0;
  double mu = 0.0;  //!< = shear modulus G
};

//! Young's modulus (MPa) and Poisson's ratio of an isotropic material.
struct YoungPoisson {
  double youngs_modulus = 0.0;
  double poisson_ratio = 0.0;
};

//! Isotropic stiffness (Voigt, engineering shear): C11 = λ+2μ, C12 = λ, C44 = μ.
//! Throws InputError unless E > 0 and −1 < ν < 0.5.
Matrix6d isotropic_stiffness(double youngs_modulus, double poisson_ratio);

//! λ = Eν/((1+ν)(1−2ν)), μ = E/(2(1+ν)). Throws InputError unless E > 0 and −1 < ν < 0.5.
Lame lame_from_young_poisson(double youngs_modulus, double poisson_ratio);
//! E = μ(3λ+2μ)/(λ+μ), ν = λ/(2(λ+μ)). Throws InputError unless μ > 0 and 3λ+2μ > 0.
YoungPoisson young_poisson_from_lame(double lambda, double mu);

//! Bulk modulus K = E/(3(1−2ν)) and shear modulus G = E/(2(1+ν)) of an isotropic material.
double bulk_modulus(double youngs_modulus, double poisson_ratio);
double shear_modulus(double youngs_modulus, double poisson_ratio);

//! S = C⁻¹ (same Voigt convention). Throws InputError if C is singular (to relative 1e-14).
Matrix6d compliance(const Matrix6d& stiffness);

//! Engineering constants per axis, read off a compliance matrix S (any symmetry):
//! E_i = 1/S_ii, ν_ij = −S_ij/S_ii (contraction along j under uniaxial stress along i),
//! G_i = 1/S_(3+i)(3+i) (G_yz, G_zx, G_xy).
struct EngineeringConstants {
  Eigen::Vector3d youngs_modulus = Eigen::Vector3d::Zero();  //!< E_x, E_y, E_z (MPa)
  Eigen::Matrix3d poisson_ratio = Eigen::Matrix3d::Zero();   //!< ν_ij, zero diagonal
  Eigen::Vector3d shear_modulus = Eigen::Vector3d::Zero();   //!< G_yz, G_zx, G_xy (MPa)
};
//! Throws InputError if a diagonal entry of S is not positive.
EngineeringConstants engineering_constants(const Matrix6d& compliance);

//! Cubic anisotropy A = 2(1+ν)G/E (thesis eq. 5.2); 1 for an isotropic material. For a cubic
//! tensor it equals Zener's ratio 2C44/(C11−C12).
double cubic_anisotropy(double youngs_modulus, double poisson_ratio, double shear_modulus);
//! Eq. 5.2 evaluated on the axis averages of E, ν (off-diagonal mean) and G of S = C⁻¹: exact for
//! cubic tensors, a summary for others. Throws InputError if C is singular.
double cubic_anisotropy(const Matrix6d& stiffness);

//! Voigt, Reuss and Hill estimates of the bulk and shear moduli of an anisotropic stiffness
//! (Hill 1952, "The elastic behaviour of a crystalline aggregate"; engineering Voigt form):
//!   K_V = [(C11+C22+C33) + 2(C12+C23+C13)]/9,  G_V = [(C11+C22+C33) − (C12+C23+C13)
//!   + 3(C44+C55+C66)]/15,  K_R = 1/[(S11+S22+S33) + 2(S12+S23+S13)],
//!   G_R = 15/[4(S11+S22+S33) − 4(S12+S23+S13) + 3(S44+S55+S66)],  Hill = (Voigt+Reuss)/2.
//! K_R ≤ K_V and G_R ≤ G_V; for a cubic tensor K_V = K_R = (C11+2C12)/3.
struct ModulusEstimates {
  double bulk_voigt = 0.0, bulk_reuss = 0.0, bulk_hill = 0.0;
  double shear_voigt = 0.0, shear_reuss = 0.0, shear_hill = 0.0;
};
//! Reuss and Hill values are 0 if C is singular (a structure that is free to move in some mode).
ModulusEstimates modulus_estimates(const Matrix6d& stiffness);

//! Hashin–Shtrikman upper bounds (MPa) for a porous material: an isotropic solid (bulk K, shear G)
//! at volume fraction f, the rest void. From the two-phase bounds (Hashin & Shtrikman 1963,
//! "A variational approach to the theory of the elastic behaviour of multiphase materials",
//! J. Mech. Phys. Solids 11:127–140, the upper bounds with phase 1 = the solid and phase 2 = void,
//! K2 = G2 = 0; the simplified forms are derived in elasticity.cpp):
//!   K_HS+ = K + (1−f) / (1/(0−K) + 3f/(3K+4G))             = 4fKG / (3K(1−f) + 4G)
//!   G_HS+ = G + (1−f) / (1/(0−G) + 6f(K+2G)/(5G(3K+4G)))   = fG(9K+8G) / (9K+8G + 6(1−f)(K+2G))
//! The bounds hold for statistically isotropic composites; both equal the solid's at f = 1 and
//! vanish at f = 0. Throws InputError unless K > 0, G > 0 and 0 ≤ f ≤ 1.
struct HashinShtrikmanBounds {
  double bulk = 0.0;
  double shear = 0.0;
};
HashinShtrikmanBounds hashin_shtrikman_upper_porous(double bulk, double shear, double solid_fraction);

//! True if C is symmetric to relative_tolerance·max|C_ij| and its symmetric part has only positive
//! eigenvalues (smallest > relative_tolerance·largest).
bool is_symmetric_positive_definite(const Matrix6d& stiffness, double relative_tolerance = 1e-10);

//! Largest departure from cubic symmetry (axes along x, y, z), relative to max|C_ij|: the spread of
//! {C11, C22, C33}, of {C12, C13, C23}, of {C44, C55, C66}, and the largest |C_ij| among the other
//! 24 off-diagonal entries (normal–shear and shear–shear couplings). 0 for an exactly cubic tensor;
//! 0 for C = 0.
double cubic_symmetry_error(const Matrix6d& stiffness);

}  // namespace fabkit::texture
