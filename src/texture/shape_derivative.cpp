#include "texture/shape_derivative.h"

#include <algorithm>
#include <map>

#include "core/error.h"
#include "texture/p2_element.h"
#include "texture/triangle_quadrature.h"

namespace fabkit::texture {

namespace {

// The four faces of a tet, as local corners (face f is opposite corner f).
constexpr int kFace[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};
// The energy densities integrated: W00 W11 W22 (→ dC11), W01 W02 W12 (→ dC12), W33 (→ dC44),
// as pairs of the four cases of CubicCellFields::chi.
constexpr int kPairs[7][2] = {{0, 0}, {1, 1}, {2, 2}, {0, 1}, {0, 2}, {1, 2}, {3, 3}};

using Integrals = Eigen::Matrix<double, 7, Eigen::Dynamic>;

struct BoundaryFace {
  int element, face;
};

// Material boundary faces of the octant: faces of one element only, except those on a mirror
// plane through the centre or on a cell face (cuts of the tiling's material, not ∂ω).
std::vector<BoundaryFace> material_faces(const CubicCellFields& fields, double tol) {
  std::map<std::array<int, 3>, BoundaryFace> faces;
  for (int t = 0; t < static_cast<int>(fields.elements.size()); ++t)
    for (int f = 0; f < 4; ++f) {
      std::array<int, 3> key = {fields.elements[t][kFace[f][0]], fields.elements[t][kFace[f][1]],
                                fields.elements[t][kFace[f][2]]};
      std::sort(key.begin(), key.end());
      auto [it, fresh] = faces.emplace(key, BoundaryFace{t, f});
      if (!fresh) it->second.element = -1;
    }
  std::vector<BoundaryFace> out;
  for (const auto& [key, face] : faces) {
    if (face.element < 0) continue;
    bool cut = false;
    for (int a = 0; a < 3 && !cut; ++a)
      for (double plane : {fields.centre[a], fields.cell_max[a]}) {
        bool all = true;
        for (int v : key) all = all && std::abs(fields.nodes[v][a] - plane) <= tol;
        cut = cut || all;
      }
    if (!cut) out.push_back(face);
  }
  return out;
}

double cell_tolerance(const CubicCellFields& fields) { return 2e-7 * (fields.cell_max - fields.centre).maxCoeff(); }

// The element's nodal fluctuations of the four cases, 30 × 4.
Eigen::Matrix<double, 30, 4> element_chi(const CubicCellFields& fields, const std::array<int, 10>& e) {
  Eigen::Matrix<double, 30, 4> chi;
  for (int n = 0; n < 10; ++n) chi.middleRows<3>(3 * n) = fields.chi.middleRows<3>(3 * e[n]);
  return chi;
}

std::array<Vec3, 4> element_corners(const CubicCellFields& fields, const std::array<int, 10>& e) {
  return {fields.nodes[e[0]], fields.nodes[e[1]], fields.nodes[e[2]], fields.nodes[e[3]]};
}

// Eq. 5.13: ∫ W_kl v·n dA over the material faces.
Integrals boundary_integrals(const CubicCellFields& fields, const ShapeVelocity& velocity) {
  Integrals integral = Integrals::Zero(7, velocity.parameters());
  const Matrix6d& c = fields.base_stiffness;
  for (const BoundaryFace& bf : material_faces(fields, cell_tolerance(fields))) {
    const auto& e = fields.elements[bf.element];
    const std::array<Vec3, 4> corners = element_corners(fields, e);
    const Eigen::Matrix<double, 4, 3> grad_lambda = barycentric_gradients(corners);
    const Vec3 &p0 = corners[kFace[bf.face][0]], &p1 = corners[kFace[bf.face][1]], &p2 = corners[kFace[bf.face][2]];
    const double area = 0.5 * (p1 - p0).cross(p2 - p0).norm();
    const Eigen::Matrix<double, 30, 4> chi = element_chi(fields, e);
    for (const TrianglePoint& q : triangle_rule_degree5()) {
      double lam[4] = {0, 0, 0, 0};
      for (int k = 0; k < 3; ++k) lam[kFace[bf.face][k]] = q.barycentric[k];
      // Total strains e^k − ε(χ^k) of the four cases (eq. 5.12's e^ij + ε(w^ij), w = −χ).
      Eigen::Matrix<double, 6, 4> strain = -p2_strain_matrix(p2_shape_gradients(grad_lambda, lam)) * chi;
      for (int k = 0; k < 4; ++k) strain(k, k) += 1.0;
      const Eigen::Matrix<double, 6, 4> stress = c * strain;
      const Eigen::VectorXd vn =
          velocity.normal_velocity(q.barycentric[0] * p0 + q.barycentric[1] * p1 + q.barycentric[2] * p2);
      for (int k = 0; k < 7; ++k)
        integral.row(k) += (q.weight * area * strain.col(kPairs[k][0]).dot(stress.col(kPairs[k][1]))) * vn.transpose();
    }
  }
  return integral;
}

// Voigt (engineering shear) of a symmetric 3×3 tensor.
Eigen::Matrix<double, 6, 1> voigt(const Eigen::Matrix3d& t) {
  Eigen::Matrix<double, 6, 1> v;
  v << t(0, 0), t(1, 1), t(2, 2), t(1, 2) + t(2, 1), t(0, 2) + t(2, 0), t(0, 1) + t(1, 0);
  return v;
}

// The volume form: d/dt of Σ_tets ∫ ε_k : C : ε_l as the nodes move by t·V, χ fixed.
Integrals volume_integrals(const CubicCellFields& fields,
                           const std::vector<Eigen::Matrix<double, 3, Eigen::Dynamic>>& node_velocity,
                           int num_parameters) {
  Integrals integral = Integrals::Zero(7, num_parameters);
  const Matrix6d& c = fields.base_stiffness;
  for (size_t t = 0; t < fields.elements.size(); ++t) {
    const auto& e = fields.elements[t];
    bool moves = false;
    for (int k = 0; k < 4; ++k) moves = moves || node_velocity[e[k]].size() > 0;
    if (!moves) continue;
    const std::array<Vec3, 4> corners = element_corners(fields, e);
    double signed_volume = 0.0;
    const Eigen::Matrix<double, 4, 3> grad_lambda = barycentric_gradients(corners, &signed_volume);
    const double w = std::abs(signed_volume) / 4.0;
    // ∇V of each parameter (V linear on the tet: the P2 geometry follows its corners).
    std::vector<Eigen::Matrix3d> grad_v(num_parameters, Eigen::Matrix3d::Zero());
    for (int k = 0; k < 4; ++k)
      if (node_velocity[e[k]].size() > 0)
        for (int a = 0; a < num_parameters; ++a) grad_v[a] += node_velocity[e[k]].col(a) * grad_lambda.row(k);
    const Eigen::Matrix<double, 30, 4> chi = element_chi(fields, e);
    for (int q = 0; q < 4; ++q) {
      double lam[4];
      tet_rule_degree2(q, lam);
      const Eigen::Matrix<double, 10, 3> g = p2_shape_gradients(grad_lambda, lam);
      std::array<Eigen::Matrix3d, 4> grad_chi;
      Eigen::Matrix<double, 6, 4> strain;
      for (int k = 0; k < 4; ++k) {
        grad_chi[k] = Eigen::Map<const Eigen::Matrix<double, 3, 10>>(chi.col(k).data()) * g;
        strain.col(k) = -voigt(0.5 * (grad_chi[k] + grad_chi[k].transpose()));
        strain(k, k) += 1.0;
      }
      const Eigen::Matrix<double, 6, 4> stress = c * strain;
      for (int a = 0; a < num_parameters; ++a) {
        const double div = grad_v[a].trace();
        Eigen::Matrix<double, 6, 4> d_strain;
        for (int k = 0; k < 4; ++k) {
          const Eigen::Matrix3d m = grad_chi[k] * grad_v[a];
          d_strain.col(k) = voigt(0.5 * (m + m.transpose()));
        }
        const Eigen::Matrix<double, 6, 4> d_stress = c * d_strain;
        for (int k = 0; k < 7; ++k) {
          const int i = kPairs[k][0], j = kPairs[k][1];
          integral(k, a) += w * (strain.col(i).dot(stress.col(j)) * div + d_strain.col(i).dot(stress.col(j)) +
                                 strain.col(i).dot(d_stress.col(j)));
        }
      }
    }
  }
  return integral;
}

}  // namespace

std::vector<Eigen::Matrix<double, 3, Eigen::Dynamic>> surface_node_velocities(const CubicCellFields& fields,
                                                                            const ShapeVelocity& velocity) {
  const double tol = cell_tolerance(fields);
  const double half = (fields.cell_max - fields.centre).maxCoeff();
  // The base tetrahedron's faces (symmetry.h: 1 ≥ x ≥ y ≥ z ≥ 0 about the centre): unit normals
  // and whether a point r (centre-relative) lies on them.
  const std::array<Vec3, 4> face_normal = {Vec3::UnitZ(), Vec3(0, 1, -1).normalized(), Vec3(1, -1, 0).normalized(),
                                           Vec3::UnitX()};
  const auto on_face = [&](const Vec3& r, int f) {
    switch (f) {
      case 0: return std::abs(r.z()) <= tol;
      case 1: return std::abs(r.y() - r.z()) <= tol;
      case 2: return std::abs(r.x() - r.y()) <= tol;
      default: return std::abs(r.x() - half) <= tol;
    }
  };
  std::vector<Eigen::Matrix<double, 3, Eigen::Dynamic>> out(fields.nodes.size());
  for (const BoundaryFace& bf : material_faces(fields, tol))
    for (int k = 0; k < 3; ++k) {
      const int node = fields.elements[bf.element][kFace[bf.face][k]];
      if (out[node].size() > 0) continue;
      // The velocity is evaluated at the node's image r in the base tetrahedron and mapped back by
      // the signed permutation g with g r = y, so the motion is exactly O_h-symmetric (ties between
      // mirror-image bars are broken alike in every image).
      const Vec3 y = fields.nodes[node] - fields.centre;
      std::array<int, 3> order = {0, 1, 2};
      std::stable_sort(order.begin(), order.end(), [&](int i, int j) { return std::abs(y[i]) > std::abs(y[j]); });
      Vec3 r;
      Eigen::Matrix3d g = Eigen::Matrix3d::Zero();
      for (int i = 0; i < 3; ++i) {
        r[i] = std::abs(y[order[i]]);
        g(order[i], i) = y[order[i]] < 0 ? -1.0 : 1.0;
      }
      Vec3 n;
      Eigen::Matrix<double, 3, Eigen::Dynamic> v = velocity.velocity_vectors(fields.centre + r, &n);
      // On a mirror plane (a face of the base tetrahedron; the cell faces are mirror planes of the
      // tiling) the symmetric motion is within the plane. Where the surface meets its mirror image
      // there (a crease), the point stays on both: V = (v·n) P n / |P n|², P the projection onto
      // the plane(s).
      Eigen::Matrix3d projection = Eigen::Matrix3d::Identity();
      bool on_mirror = false;
      for (int f = 0; f < 4; ++f)
        if (on_face(r, f)) {
          on_mirror = true;
          Vec3 m = projection * face_normal[f];
          if (m.norm() > 1e-9) {
            m.normalize();
            projection -= m * m.transpose();
          }
        }
      if (on_mirror) {
        const Vec3 pn = projection * n;
        const double scale = std::max(pn.squaredNorm(), 0.25);
        v = pn * (n.transpose() * v) / scale;
      }
      out[node] = g * v;
    }
  return out;
}

namespace {

void check_fields(const CubicCellFields& fields) {
  if (fields.chi.cols() != 4 || fields.chi.rows() != 3 * static_cast<Eigen::Index>(fields.nodes.size()))
    throw InternalError("shape derivative: octant fields are missing");
}

// dC11, dC12, dC44 of each parameter from the octant integrals of the seven densities.
std::vector<Matrix6d> cubic_derivatives(const CubicCellFields& fields, const Integrals& integral) {
  std::vector<Matrix6d> out(integral.cols(), Matrix6d::Zero());
  for (int a = 0; a < static_cast<int>(integral.cols()); ++a) {
    // The octant's integral over its volume |Y| / 8 is the cell's over |Y| (mirror invariance).
    const double c11 = (integral(0, a) + integral(1, a) + integral(2, a)) / (3.0 * fields.octant_volume);
    const double c12 = (integral(3, a) + integral(4, a) + integral(5, a)) / (3.0 * fields.octant_volume);
    const double c44 = integral(6, a) / fields.octant_volume;
    Matrix6d& d = out[a];
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) d(i, j) = c12;
      d(i, i) = c11;
      d(i + 3, i + 3) = c44;
    }
  }
  return out;
}

}  // namespace

std::vector<Matrix6d> cubic_shape_derivative(const CubicCellFields& fields, const ShapeVelocity& velocity,
                                             ShapeDerivativeForm form, BoundaryStats* stats) {
  check_fields(fields);
  if (stats) {
    *stats = {};
    for (const BoundaryFace& bf : material_faces(fields, cell_tolerance(fields))) {
      const auto& e = fields.elements[bf.element];
      const Vec3 &p0 = fields.nodes[e[kFace[bf.face][0]]], &p1 = fields.nodes[e[kFace[bf.face][1]]],
                 &p2 = fields.nodes[e[kFace[bf.face][2]]];
      ++stats->faces;
      stats->area_mm2 += 0.5 * (p1 - p0).cross(p2 - p0).norm();
    }
  }
  if (form == ShapeDerivativeForm::kBoundary) return cubic_derivatives(fields, boundary_integrals(fields, velocity));
  return cubic_shape_derivative(fields, surface_node_velocities(fields, velocity));
}

std::vector<Matrix6d> cubic_shape_derivative(const CubicCellFields& fields,
                                             const std::vector<Eigen::Matrix<double, 3, Eigen::Dynamic>>& node_velocity) {
  check_fields(fields);
  if (node_velocity.size() != fields.nodes.size()) throw InternalError("shape derivative: one velocity per node");
  int num_parameters = -1;
  for (const auto& v : node_velocity)
    if (v.size() > 0) {
      if (num_parameters >= 0 && v.cols() != num_parameters)
        throw InternalError("shape derivative: node velocities of different widths");
      num_parameters = static_cast<int>(v.cols());
    }
  if (num_parameters < 0) return {};
  return cubic_derivatives(fields, volume_integrals(fields, node_velocity, num_parameters));
}

Matrix6d compliance_derivative(const Matrix6d& compliance, const Matrix6d& stiffness_derivative) {
  return -compliance * stiffness_derivative * compliance;
}

}  // namespace fabkit::texture
