// Shape velocities of a pattern's parameters (thesis §5.5, Fig. 5.15 right): the normal speed
// v·n at which the inflated boundary ∂ω moves when one parameter p_α (a node offset or a
// thickness, Pattern::parameters()) changes at unit speed.
//
// The boundary is a level set of φ(x; p) = min over bars of the round-cone distance
// (strut_field.h): φ(x(t); p(t)) = const gives v·n = −(∂φ/∂p_α) / |∇φ|, with n = ∇φ/|∇φ| the
// outward normal. Through the min, ∂φ/∂p_α is the derivative of the nearest bar's distance; a
// bar's distance depends on its end centres a, b and radii ra, rb (RoundConeGradient), and those
// on the parameters: a node's position is affine in its offsets (barycentric on its simplex,
// symmetry.h) and mapped by the O_h element that made it (Fig. 5.9), a radius is half the
// thickness of its node or edge orbit.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "texture/pattern.h"
#include "texture/strut_field.h"

namespace fabkit::texture {

class ShapeVelocity {
 public:
  //! For the pattern meshed as a cell of `cell_size_mm` (0 = the pattern's): points and
  //! velocities in mm, the cell [0, s]³ (as CellMesh). The pattern must be valid.
  explicit ShapeVelocity(const Pattern& pattern, double cell_size_mm = 0.0);
  //! The same with `wire` = expand_pattern(pattern) already at hand.
  ShapeVelocity(const Pattern& pattern, const WireNetwork& wire, double cell_size_mm = 0.0);

  int parameters() const { return num_parameters_; }
  double cell_size_mm() const { return cell_size_mm_; }

  //! v·n of every parameter at x (mm per unit of the parameter: offsets are barycentric, so
  //! per unit of barycentric coordinate; thicknesses per mm), outward positive. Zero where no bar
  //! is within reach (far from the surface).
  Eigen::VectorXd normal_velocity(const Vec3& x_mm) const;

  //! The same at many points: row i is normal_velocity(points[i]).
  Eigen::MatrixXd normal_velocities(const std::vector<Vec3>& points_mm) const;

  //! The level set's motion at x as vectors: column α is (v·n)_α n(x), n = ∇φ/|∇φ| at x (the
  //! point moves normally and stays on its level set to first order). 3 × P, zero far away.
  Eigen::Matrix<double, 3, Eigen::Dynamic> velocity_vectors(const Vec3& x_mm, Vec3* normal = nullptr) const;

 private:
  //! v·n per parameter and n at x; false far from every bar.
  bool evaluate(const Vec3& x_mm, Eigen::VectorXd& vn, Vec3& normal) const;

  int num_parameters_ = 0;
  double cell_size_mm_ = 0.0;
  double to_mm_ = 0.0;  //!< mm per cell unit
  //! Per wire node: ∂position/∂p (cell units), 3 × P.
  std::vector<Eigen::Matrix<double, 3, Eigen::Dynamic>> node_jacobian_;
  std::vector<std::array<int, 2>> edges_;  //!< the wire network's
  std::vector<int> bar_edge_;              //!< per bar of field_: its wire edge
  //! Per wire edge and end: ∂r/∂p (cell units per unit of the parameter).
  std::vector<std::array<Eigen::VectorXd, 2>> end_radius_gradient_;
  StrutField field_;
};

//! The Jacobian ∂x_n/∂p (cell units) of every node of expand_pattern(pattern): for the node made
//! as g·x_b from base node b, g times the derivative of x_b in its own offsets.
std::vector<Eigen::Matrix<double, 3, Eigen::Dynamic>> node_position_jacobians(const Pattern& pattern,
                                                                            const WireNetwork& wire);

}  // namespace fabkit::texture
