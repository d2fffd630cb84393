#include "core/field/curvature.h"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <string>

#include "core/error.h"

namespace fabkit {

namespace {

using Mat3 = Eigen::Matrix3d;

// A face whose normal has |cross| below this fraction of (longest edge)^2 has a sine of its
// largest angle of ~1e-12: its own normal is numerical noise.
constexpr double kDegenerateRatio = 1e-12;

void check_input(const Mesh& mesh, const CurvatureOptions& options) {
  if (options.smoothing_passes < 0) throw InputError("curvature: smoothing_passes must be >= 0");
  for (int v = 0; v < mesh.num_vertices(); ++v) {
    if (!mesh.positions[v].allFinite())
      throw InputError("mesh vertex " + std::to_string(v) + " has a non-finite coordinate");
  }
}

Vec3 any_orthogonal(const Vec3& d) {
  // The axis least aligned with d gives a well-conditioned cross product.
  int axis = 0;
  d.cwiseAbs().minCoeff(&axis);
  const Vec3 o = d.cross(Vec3::Unit(axis));
  return o.norm() > 0 ? Vec3(o.normalized()) : Vec3::UnitZ();
}

// Per-vertex integrated normal-cycle tensor and the barycentric area it is spread over.
struct VertexTensors {
  std::vector<Mat3> integral;
  std::vector<double> area;
};

// Cohen-Steiner & Morvan 2003, eq. for the anisotropic curvature measure:
// H(B) = Σ_e β(e) |e ∩ B| ē ēᵀ. Each edge is split half to each endpoint, so that
// B = barycentric vertex cell and Σ_v H_v is the whole surface's measure.
VertexTensors vertex_tensors(const Mesh& mesh, const Topology& topo, int smoothing_passes) {
  const int nv = mesh.num_vertices();
  VertexTensors t{std::vector<Mat3>(nv, Mat3::Zero()), std::vector<double>(nv, 0.0)};
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const double a = face_area(mesh, f) / 3.0;
    for (int v : mesh.faces[f]) t.area[v] += a;
  }
  for (int e = 0; e < topo.num_edges(); ++e) {
    if (topo.edge_valence(e) != 2) continue;  // boundary or non-manifold: no defined bending
    const int f = topo.edge_face_list[topo.edge_face_offsets[e]];
    const int g = topo.edge_face_list[topo.edge_face_offsets[e] + 1];
    // Orientation of the edge inside f; g must run it the other way for a signed angle.
    const auto& [va, vb] = topo.edges[e];
    int k = 0;
    while (topo.face_edges[f][k] != e) ++k;
    const bool f_forward = mesh.faces[f][k] == va;
    int kg = 0;
    while (topo.face_edges[g][kg] != e) ++kg;
    const bool g_forward = mesh.faces[g][kg] == va;
    if (f_forward == g_forward) continue;  // inconsistently oriented pair
    const Vec3 d = f_forward ? Vec3(mesh.positions[vb] - mesh.positions[va])
                             : Vec3(mesh.positions[va] - mesh.positions[vb]);
    const double len = d.norm();
    if (!(len > 0)) continue;
    const Vec3 nf = face_normal(mesh, f);
    const Vec3 ng = face_normal(mesh, g);
    // Positive on convex edges: (n_f × n_g) points along the edge as f runs it.
    const double beta = std::atan2(nf.cross(ng).dot(d) / len, nf.dot(ng));
    const Mat3 h = (0.5 * beta / len) * (d * d.transpose());
    t.integral[va] += h;
    t.integral[vb] += h;
  }
  for (int pass = 0; pass < smoothing_passes; ++pass) {
    VertexTensors s = t;
    for (const auto& [a, b] : topo.edges) {
      s.integral[a] += t.integral[b];
      s.integral[b] += t.integral[a];
      s.area[a] += t.area[b];
      s.area[b] += t.area[a];
    }
    t = std::move(s);
  }
  return t;
}

// Principal curvatures of the tensor t restricted to the plane (t1, t2 = n × t1).
// The normal-cycle tensor has its eigenvalues swapped against the shape operator: the edge
// direction carries the bending across it (CSM 2003; Alliez et al., "Anisotropic polygonal
// remeshing", 2003), so the curvature along an eigenvector is the eigenvalue of the orthogonal one.
void principal(const Mat3& t, const Vec3& n, const Vec3& t1, PrincipalCurvatures& out, int i) {
  const Vec3 t2 = n.cross(t1);
  const double a = t1.dot(t * t1);
  const double b = 0.5 * (t1.dot(t * t2) + t2.dot(t * t1));
  const double c = t2.dot(t * t2);
  const double mean = 0.5 * (a + c);
  const double radius = std::hypot(0.5 * (a - c), b);
  const double psi = 0.5 * std::atan2(2.0 * b, a - c);  // eigenvector of the larger eigenvalue
  const Vec3 dir_max = -std::sin(psi) * t1 + std::cos(psi) * t2;
  out.max_direction[i] = dir_max;
  out.min_direction[i] = n.cross(dir_max);
  out.kappa_max[i] = mean + radius;
  out.kappa_min[i] = mean - radius;
}

void resize(PrincipalCurvatures& pc, int n) {
  pc.max_direction.assign(n, Vec3::Zero());
  pc.min_direction.assign(n, Vec3::Zero());
  pc.kappa_max.assign(n, 0.0);
  pc.kappa_min.assign(n, 0.0);
}

}  // namespace

std::vector<Vec3> face_plane_normals(const Mesh& mesh, const Topology& topo) {
  const int nf = mesh.num_faces();
  std::vector<Vec3> normals(nf, Vec3::Zero());
  std::vector<int> degenerate;
  for (int f = 0; f < nf; ++f) {
    const Tri& t = mesh.faces[f];
    const Vec3& p0 = mesh.positions[t[0]];
    const Vec3& p1 = mesh.positions[t[1]];
    const Vec3& p2 = mesh.positions[t[2]];
    const Vec3 c = (p1 - p0).cross(p2 - p0);
    const double lmax2 =
        std::max({(p1 - p0).squaredNorm(), (p2 - p1).squaredNorm(), (p0 - p2).squaredNorm()});
    if (c.norm() > kDegenerateRatio * lmax2 && lmax2 > 0)
      normals[f] = c.normalized();
    else
      degenerate.push_back(f);
  }
  for (int f : degenerate) {
    Vec3 sum = Vec3::Zero();
    for (int k = 0; k < 3; ++k) {
      const int g = topo.neighbor(f, k);
      if (g >= 0) sum += normals[g];  // zero for degenerate neighbours
    }
    if (sum.norm() > 1e-6) {
      normals[f] = sum.normalized();
      continue;
    }
    const Tri& t = mesh.faces[f];
    Vec3 longest = Vec3::Zero();
    for (int k = 0; k < 3; ++k) {
      const Vec3 d = mesh.positions[t[(k + 1) % 3]] - mesh.positions[t[k]];
      if (d.squaredNorm() > longest.squaredNorm()) longest = d;
    }
    normals[f] = longest.squaredNorm() > 0 ? any_orthogonal(longest) : Vec3(Vec3::UnitZ());
  }
  return normals;
}

PrincipalCurvatures face_principal_curvatures(const Mesh& mesh, const Topology& topo,
                                              const CurvatureOptions& options) {
  check_input(mesh, options);
  FABKIT_ASSERT(static_cast<int>(topo.face_edges.size()) == mesh.num_faces(),
                "topology does not belong to this mesh");
  const VertexTensors vt = vertex_tensors(mesh, topo, options.smoothing_passes);
  const std::vector<Vec3> normals = face_plane_normals(mesh, topo);
  PrincipalCurvatures out;
  resize(out, mesh.num_faces());
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const Tri& t = mesh.faces[f];
    Mat3 sum = Mat3::Zero();
    double area = 0.0;
    for (int v : t) {
      sum += vt.integral[v];
      area += vt.area[v];
    }
    const Mat3 tensor = area > 0 ? Mat3(sum / area) : Mat3::Zero();
    const Vec3& n = normals[f];
    // The first edge projected into the plane gives a frame that moves with the mesh.
    Vec3 t1 = mesh.positions[t[1]] - mesh.positions[t[0]];
    t1 -= n.dot(t1) * n;
    t1 = t1.norm() > 0 ? Vec3(t1.normalized()) : any_orthogonal(n);
    principal(tensor, n, t1, out, f);
  }
  return out;
}

PrincipalCurvatures vertex_principal_curvatures(const Mesh& mesh, const Topology& topo,
                                                const CurvatureOptions& options) {
  check_input(mesh, options);
  FABKIT_ASSERT(static_cast<int>(topo.face_edges.size()) == mesh.num_faces(),
                "topology does not belong to this mesh");
  const VertexTensors vt = vertex_tensors(mesh, topo, options.smoothing_passes);
  const std::vector<Vec3> face_normals = face_plane_normals(mesh, topo);
  const int nv = mesh.num_vertices();
  std::vector<Vec3> normals(nv, Vec3::Zero());
  for (int f = 0; f < mesh.num_faces(); ++f) {
    // Area weights; a tiny floor keeps vertices surrounded by degenerate faces oriented.
    const double w = face_area(mesh, f) + 1e-300;
    for (int v : mesh.faces[f]) normals[v] += w * face_normals[f];
  }
  PrincipalCurvatures out;
  resize(out, nv);
  for (int v = 0; v < nv; ++v) {
    if (topo.vertex_face_offsets[v] == topo.vertex_face_offsets[v + 1]) continue;
    const Vec3 n = normals[v].norm() > 0 ? Vec3(normals[v].normalized()) : Vec3(Vec3::UnitZ());
    const Mat3 tensor = vt.area[v] > 0 ? Mat3(vt.integral[v] / vt.area[v]) : Mat3::Zero();
    principal(tensor, n, any_orthogonal(n), out, v);
  }
  return out;
}

}  // namespace fabkit
