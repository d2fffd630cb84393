// The in-plane deformation of a triangle (the strain of thesis §4.2.1 and of the projective-
// dynamics strain constraint [BML⁺14]): its 3×2 deformation gradient, the closed-form 3×2 SVD,
// the projection onto clamped singular values, and the max principal stretch. Inline: these run
// once per triangle per local step of the extraction simulation.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "core/mesh.h"

namespace fabkit {

using Mat32 = Eigen::Matrix<double, 3, 2>;


// G (3×2) with F = Σ_k x_k G.row(k) = [x1 − x0, x2 − x0]·Dm⁻¹, the in-plane deformation gradient
// (3×2) of [BML⁺14] "strain" constraint: Dm holds the rest edges in an orthonormal frame of the rest
// triangle's plane. Returns false for a degenerate rest triangle.
inline bool gradient_operator(const Vec3& p0, const Vec3& p1, const Vec3& p2, Mat32& g) {
  const Vec3 e1 = p1 - p0, e2 = p2 - p0;
  const Vec3 n = e1.cross(e2);
  const double len1 = e1.norm(), area2 = n.norm();
  if (!(len1 > 0.0) || !(area2 > 1e-14 * std::max(e1.squaredNorm(), e2.squaredNorm()))) return false;
  const Vec3 t1 = e1 / len1, t2 = (n / area2).cross(t1);
  Eigen::Matrix2d dm;
  dm << len1, e2.dot(t1), 0.0, e2.dot(t2);
  Mat32 b;
  b << -1, -1, 1, 0, 0, 1;
  g = b * dm.inverse();
  return true;
}

inline Mat32 deformation_gradient(const Mat32& g, const Vec3& x0, const Vec3& x1, const Vec3& x2) {
  return x0 * g.row(0) + x1 * g.row(1) + x2 * g.row(2);
}

// Singular values and vectors of a 3×2 matrix from the 2×2 eigenproblem of FᵀF (closed form, no
// iteration: this runs once per triangle per local step).
struct Svd32 {
  double s1 = 0.0, s2 = 0.0;  // s1 ≥ s2 ≥ 0
  Vec3 u1, u2;
  Eigen::Vector2d v1, v2;
};

inline Svd32 svd32(const Mat32& f) {
  const double a = f.col(0).squaredNorm(), b = f.col(0).dot(f.col(1)), c = f.col(1).squaredNorm();
  const double mean = 0.5 * (a + c), dev = std::sqrt(0.25 * (a - c) * (a - c) + b * b);
  const double l1 = mean + dev;
  // λ2 = det(FᵀF)/λ1 with det(FᵀF) = |f0 × f1|²: no cancellation for nearly degenerate F.
  const double l2 = l1 > 0.0 ? f.col(0).cross(f.col(1)).squaredNorm() / l1 : 0.0;
  Svd32 r;
  r.s1 = std::sqrt(l1);
  r.s2 = std::sqrt(l2);
  // Eigenvector of λ1: (λ1 − c, b) or (b, λ1 − a), whichever is better conditioned.
  const Eigen::Vector2d cand1(l1 - c, b), cand2(b, l1 - a);
  Eigen::Vector2d v = cand1.squaredNorm() >= cand2.squaredNorm() ? cand1 : cand2;
  const double vn = v.norm();
  r.v1 = vn > 1e-300 ? Eigen::Vector2d(v / vn) : Eigen::Vector2d(1.0, 0.0);  // isotropic: any basis
  r.v2 = Eigen::Vector2d(-r.v1.y(), r.v1.x());
  const Vec3 fv1 = f * r.v1;
  r.u1 = r.s1 > 1e-300 ? Vec3(fv1 / r.s1) : Vec3::UnitX();
  Vec3 w = f * r.v2;
  w -= r.u1 * r.u1.dot(w);  // re-orthogonalize (exact arithmetic gives Fv2 ⊥ Fv1)
  const double wn = w.norm();
  if (wn > 1e-12 * std::max(r.s1, 1e-300)) {
    r.u2 = w / wn;
  } else {  // rank-deficient F: every unit vector ⊥ u1 is an equally close choice
    const Vec3 axis = std::abs(r.u1.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
    r.u2 = r.u1.cross(axis).normalized();
  }
  return r;
}

// Closest point of {U Σ* Vᵀ : Σ* ∈ [lo, hi]²} to F in the Frobenius norm ([BML⁺14] strain
// constraint; clamping the singular values is optimal by von Neumann's trace inequality). For F of
// full rank, FᵀF = V Σ² Vᵀ gives T = U clamp(Σ) Vᵀ = F · V diag(clamp(σ_i)/σ_i) Vᵀ, which needs
// neither U nor, when both factors agree, V.
inline Mat32 project_strain(const Mat32& f, double lo, double hi) {
  const double a = f.col(0).squaredNorm(), b = f.col(0).dot(f.col(1)), c = f.col(1).squaredNorm();
  const double mean = 0.5 * (a + c), dev = std::sqrt(0.25 * (a - c) * (a - c) + b * b);
  const double l1 = mean + dev;
  const double l2 = l1 > 0.0 ? f.col(0).cross(f.col(1)).squaredNorm() / l1 : 0.0;  // as in svd32
  if (l2 > 1e-16 * l1) {
    const double s1 = std::sqrt(l1), s2 = std::sqrt(l2);
    const double k1 = std::clamp(s1, lo, hi) / s1, k2 = std::clamp(s2, lo, hi) / s2;
    Eigen::Matrix2d k = k2 * Eigen::Matrix2d::Identity();
    if (k1 != k2) {  // V diag(k1, k2) Vᵀ = k2·I + (k1 − k2)·v1 v1ᵀ
      const Eigen::Vector2d cand1(l1 - c, b), cand2(b, l1 - a);
      const Eigen::Vector2d v1 = (cand1.squaredNorm() >= cand2.squaredNorm() ? cand1 : cand2).normalized();
      k += (k1 - k2) * v1 * v1.transpose();
    }
    return f * k;
  }
  const Svd32 svd = svd32(f);  // (nearly) rank-deficient: needs the explicit U
  return std::clamp(svd.s1, lo, hi) * svd.u1 * svd.v1.transpose() +
         std::clamp(svd.s2, lo, hi) * svd.u2 * svd.v2.transpose();
}

// Largest singular value only, sqrt of the largest eigenvalue of FᵀF: the max principal stretch of
// thesis §4.2.1 ("the maximum singular value ... of the in-plane deformation gradient").
inline double sigma_max(const Mat32& f) {
  const double a = f.col(0).squaredNorm(), b = f.col(0).dot(f.col(1)), c = f.col(1).squaredNorm();
  return std::sqrt(0.5 * (a + c) + std::sqrt(0.25 * (a - c) * (a - c) + b * b));
}

}  // namespace fabkit
