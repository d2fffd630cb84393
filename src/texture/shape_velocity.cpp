#include "texture/shape_velocity.h"

#include <cmath>
#include <utility>

#include "core/error.h"
#include "texture/symmetry.h"

namespace fabkit::texture {

namespace {

// Bars of the network near the cell [−1, 1]³, binned over it with a reach well beyond any
// mesher's offset of the surface (cell_mesh.h offsets by at most half a grid spacing).
StrutField velocity_field(const WireNetwork& wire, std::vector<int>& edge_of) {
  std::vector<Strut> struts = wire_struts(wire, &edge_of);
  return StrutField(std::move(struts), Vec3::Constant(-1.05), Vec3::Constant(1.05), 24, 0.25);
}

}  // namespace

std::vector<Eigen::Matrix<double, 3, Eigen::Dynamic>> node_position_jacobians(const Pattern& pattern,
                                                                            const WireNetwork& wire) {
  const std::vector<int> used = pattern.node_orbits();
  const int num_parameters = static_cast<int>(pattern.parameters().size());
  // Columns of each used base node's offsets in parameters(), and ∂x_b/∂offset_k =
  // v_{simplex[k+1]} − v_{simplex[0]} (base_node_position: the rest of the weight on simplex[0]).
  std::vector<Eigen::Matrix<double, 3, Eigen::Dynamic>> base_jacobian(used.size());
  std::vector<int> first_column(used.size());
  int column = 0;
  for (size_t k = 0; k < used.size(); ++k) {
    const BaseNode& node = base_nodes()[used[k]];
    base_jacobian[k] = Eigen::Matrix<double, 3, Eigen::Dynamic>::Zero(3, num_parameters);
    first_column[k] = column;
    for (int j = 0; j < node.dofs(); ++j)
      base_jacobian[k].col(column + j) =
          base_tetrahedron()[node.simplex[j + 1]] - base_tetrahedron()[node.simplex[0]];
    column += node.dofs();
  }
  std::vector<Eigen::Matrix<double, 3, Eigen::Dynamic>> out(wire.positions.size());
  for (size_t n = 0; n < wire.positions.size(); ++n) {
    const int k = wire.node_orbit.at(n);
    const Vec3 base = pattern.node_position(used.at(k));
    // Any g with g·x_b = x_n: two such g differ by an element of x_b's stabilizer, which fixes
    // the simplex x_b moves on pointwise, so both give the same Jacobian.
    int found = -1;
    for (size_t g = 0; g < cube_symmetries().size() && found < 0; ++g)
      if ((apply_symmetry(cube_symmetries()[g], base) - wire.positions[n]).cwiseAbs().maxCoeff() < 1e-9)
        found = static_cast<int>(g);
    if (found < 0) throw InternalError("shape velocity: a wire node is no image of its base node");
    out[n] = cube_symmetries()[found].cast<double>() * base_jacobian[k];
  }
  return out;
}

ShapeVelocity::ShapeVelocity(const Pattern& pattern, double cell_size_mm)
    : ShapeVelocity(pattern, expand_pattern(pattern), cell_size_mm) {}

ShapeVelocity::ShapeVelocity(const Pattern& pattern, const WireNetwork& wire, double cell_size_mm)
    : num_parameters_(static_cast<int>(pattern.parameters().size())),
      cell_size_mm_(cell_size_mm > 0 ? cell_size_mm : pattern.cell_size_mm),
      to_mm_(0.5 * cell_size_mm_),
      node_jacobian_(node_position_jacobians(pattern, wire)),
      edges_(wire.edges),
      field_(velocity_field(wire, bar_edge_)) {
  // Radii in cell units are thickness / pattern.cell_size_mm (wire_struts), so each end's radius
  // moves at 1 / cell_size_mm per mm of its orbit's thickness.
  const int offsets = num_parameters_ - static_cast<int>(pattern.thickness_mm.size());
  const double dr = 1.0 / pattern.cell_size_mm;
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(num_parameters_);
  end_radius_gradient_.assign(wire.edges.size(), {zero, zero});
  for (size_t e = 0; e < wire.edges.size(); ++e)
    for (int end = 0; end < 2; ++end) {
      const int orbit = pattern.thickness_on == ThicknessOn::kNodes ? wire.node_orbit[wire.edges[e][end]]
                                                                    : wire.edge_orbit[e];
      end_radius_gradient_[e][end][offsets + orbit] = dr;
    }
}

bool ShapeVelocity::evaluate(const Vec3& x_mm, Eigen::VectorXd& vn, Vec3& normal) const {
  vn = Eigen::VectorXd::Zero(num_parameters_);
  normal = Vec3::Zero();
  const Vec3 x = (x_mm - Vec3::Constant(to_mm_)) / to_mm_;
  const int bar = field_.nearest(x);
  if (bar < 0) return false;
  const RoundConeGradient g = round_cone_gradient(x, field_.struts()[bar]);
  const int e = bar_edge_[bar];
  // ∂φ/∂p = ∂d/∂a·∂a/∂p + ∂d/∂b·∂b/∂p + ∂d/∂ra ∂ra/∂p + ∂d/∂rb ∂rb/∂p (periodic images of a bar
  // move with it), and |∇φ| = |n| = 1.
  const Eigen::RowVector3d n = g.normal.transpose();
  Eigen::VectorXd dphi = -(1.0 - g.lambda) * (n * node_jacobian_[edges_[e][0]]).transpose() -
                         g.lambda * (n * node_jacobian_[edges_[e][1]]).transpose();
  dphi -= (1.0 - g.lambda) * end_radius_gradient_[e][0] + g.lambda * end_radius_gradient_[e][1];
  vn = -dphi * to_mm_;
  normal = g.normal;
  return true;
}

Eigen::VectorXd ShapeVelocity::normal_velocity(const Vec3& x_mm) const {
  Eigen::VectorXd vn;
  Vec3 normal;
  evaluate(x_mm, vn, normal);
  return vn;
}

Eigen::Matrix<double, 3, Eigen::Dynamic> ShapeVelocity::velocity_vectors(const Vec3& x_mm, Vec3* normal) const {
  Eigen::VectorXd vn;
  Vec3 n;
  evaluate(x_mm, vn, n);
  if (normal) *normal = n;
  return n * vn.transpose();
}

Eigen::MatrixXd ShapeVelocity::normal_velocities(const std::vector<Vec3>& points_mm) const {
  Eigen::MatrixXd out(points_mm.size(), num_parameters_);
  for (size_t i = 0; i < points_mm.size(); ++i) out.row(i) = normal_velocity(points_mm[i]).transpose();
  return out;
}

}  // namespace fabkit::texture
