// Extraction simulation of a FlexMold piece: projective dynamics on a thin shell [BML⁺14] with
// plane contacts against the rigid object, driven by the detaching and moving forces of thesis
// §4.2.1 "Extraction Path". See shell_sim.h for the model.
//
// Why the system matrix stays pre-factored. [BML⁺14] keeps the global matrix constant because
// every constraint term w/2‖A S x − B p‖² contributes w SᵀAᵀA S whatever its projection p is; only
// the right-hand side changes with p. Contacts are made to fit the same mould: every vertex owns a
// contact term w_c/2‖x_i − p_i‖² for the whole simulation, and only its constraint *set* changes —
// the half-space outside the tangent plane of the object at the vertex's closest point while the
// vertex is within the contact margin, all of space otherwise (then p_i = x_i: zero energy, and in
// the global step the term merely pulls towards the previous iterate, which slows the iteration
// but never changes the converged step). The sets are chosen once per step from the positions at
// its start, so within a step the local–global loop is an alternating minimization of one fixed
// energy and cannot increase it ([BML⁺14], local/global solver; tested). Contacts are therefore
// soft within a step; any vertex still inside after the step is put back on the surface (a
// position-based correction, its velocity following), so the shell never ends a step inside.
#include "flexmold/shell_sim.h"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cmath>
#include <numeric>
#include <string>

#include "core/error.h"
#include "core/geodesic.h"
#include "core/operators.h"
#include "core/sparse.h"
#include "core/spatial.h"
#include "core/union_find.h"

namespace fabkit::flexmold {
namespace {

using Mat32 = Eigen::Matrix<double, 3, 2>;
using Points = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;  // #V×3, rows contiguous
constexpr double kInf = std::numeric_limits<double>::infinity();

// --- deformation gradient of a triangle ---------------------------------------------------------

// G (3×2) with F = Σ_k x_k G.row(k) = [x1 − x0, x2 − x0]·Dm⁻¹, the in-plane deformation gradient
// (3×2) of [BML⁺14] "strain" constraint: Dm holds the rest edges in an orthonormal frame of the rest
// triangle's plane. Returns false for a degenerate rest triangle.
bool gradient_operator(const Vec3& p0, const Vec3& p1, const Vec3& p2, Mat32& g) {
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

Mat32 deformation_gradient(const Mat32& g, const Vec3& x0, const Vec3& x1, const Vec3& x2) {
  return x0 * g.row(0) + x1 * g.row(1) + x2 * g.row(2);
}

// Singular values and vectors of a 3×2 matrix from the 2×2 eigenproblem of FᵀF (closed form, no
// iteration: this runs once per triangle per local step).
struct Svd32 {
  double s1 = 0.0, s2 = 0.0;  // s1 ≥ s2 ≥ 0
  Vec3 u1, u2;
  Eigen::Vector2d v1, v2;
};

Svd32 svd32(const Mat32& f) {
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
Mat32 project_strain(const Mat32& f, double lo, double hi) {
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
double sigma_max(const Mat32& f) {
  const double a = f.col(0).squaredNorm(), b = f.col(0).dot(f.col(1)), c = f.col(1).squaredNorm();
  return std::sqrt(0.5 * (a + c) + std::sqrt(0.25 * (a - c) * (a - c) + b * b));
}

// --- rigid fit -----------------------------------------------------------------------------------

// Best rigid transform (least squares, Kabsch 1976 / Arun, Huang, Blostein 1987) with R src + t ≈ dst.
void kabsch(const std::vector<Vec3>& src, const std::vector<Vec3>& dst, Eigen::Matrix3d& rot, Vec3& trans) {
  Vec3 cs = Vec3::Zero(), cd = Vec3::Zero();
  for (std::size_t k = 0; k < src.size(); ++k) {
    cs += src[k];
    cd += dst[k];
  }
  cs /= static_cast<double>(src.size());
  cd /= static_cast<double>(src.size());
  Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
  for (std::size_t k = 0; k < src.size(); ++k) h += (src[k] - cs) * (dst[k] - cd).transpose();
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
  if (!(svd.singularValues()[1] > 1e-9 * svd.singularValues()[0])) {
    // Points (nearly) on a line or fewer than three: the rotation about that line is undetermined;
    // keep the translation only.
    rot.setIdentity();
    trans = cd - cs;
    return;
  }
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  d(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0.0 ? -1.0 : 1.0;
  rot = svd.matrixV() * d * svd.matrixU().transpose();
  trans = cd - rot * cs;
}

// --- boxes ---------------------------------------------------------------------------------------

OrientedBox box_of(const Mesh& mesh, const Eigen::Matrix3d& axes) {
  Vec3 lo = Vec3::Constant(kInf), hi = Vec3::Constant(-kInf);
  for (const Vec3& p : mesh.positions) {
    const Vec3 l = axes.transpose() * p;
    lo = lo.cwiseMin(l);
    hi = hi.cwiseMax(l);
  }
  OrientedBox box;
  box.axes = axes;
  box.center = axes * (0.5 * (lo + hi));
  box.half_extents = 0.5 * (hi - lo);
  return box;
}

}  // namespace

// === OrientedBox =================================================================================

bool OrientedBox::contains(const Vec3& p) const {
  const Vec3 l = axes.transpose() * (p - center);
  return (l.cwiseAbs() - half_extents).maxCoeff() <= 0.0;
}

// Separating-axis test of a triangle against a box (Akenine-Möller 2001, "Fast 3D triangle-box
// overlap testing"): 3 box axes, the triangle normal, 9 edge × axis cross products.
bool OrientedBox::intersects_triangle(const Vec3& a, const Vec3& b, const Vec3& c) const {
  const Vec3 v[3] = {axes.transpose() * (a - center), axes.transpose() * (b - center),
                     axes.transpose() * (c - center)};
  const Vec3& e = half_extents;
  for (int k = 0; k < 3; ++k) {
    if (std::min({v[0][k], v[1][k], v[2][k]}) > e[k]) return false;
    if (std::max({v[0][k], v[1][k], v[2][k]}) < -e[k]) return false;
  }
  const Vec3 n = (v[1] - v[0]).cross(v[2] - v[0]);
  if (std::abs(n.dot(v[0])) > e.dot(n.cwiseAbs())) return false;
  for (int j = 0; j < 3; ++j) {
    const Vec3 f = v[(j + 1) % 3] - v[j];
    for (int k = 0; k < 3; ++k) {
      const Vec3 axis = Vec3::Unit(k).cross(f);
      const double p0 = axis.dot(v[0]), p1 = axis.dot(v[1]), p2 = axis.dot(v[2]);
      const double r = e.dot(axis.cwiseAbs());
      if (std::min({p0, p1, p2}) > r || std::max({p0, p1, p2}) < -r) return false;
    }
  }
  return true;
}

// Principal-axes box: eigenvectors of the vertex covariance (as in Gottschalk, Lin, Manocha 1996,
// "OBBTree", there over the hull triangles).
OrientedBox oriented_bounding_box(const Mesh& mesh) {
  if (mesh.positions.empty()) throw InputError("oriented_bounding_box: mesh has no vertices");
  Vec3 mean = Vec3::Zero();
  for (const Vec3& p : mesh.positions) mean += p;
  mean /= mesh.num_vertices();
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const Vec3& p : mesh.positions) cov += (p - mean) * (p - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  Eigen::Matrix3d axes = eig.eigenvectors();
  if (axes.determinant() < 0.0) axes.col(2) *= -1.0;
  const OrientedBox pca = box_of(mesh, axes);
  const OrientedBox aabb = box_of(mesh, Eigen::Matrix3d::Identity());
  return pca.volume() < aabb.volume() * (1.0 - 1e-9) ? pca : aabb;
}

double max_principal_stretch(const std::array<Vec3, 3>& rest, const std::array<Vec3, 3>& deformed) {
  Mat32 g;
  if (!gradient_operator(rest[0], rest[1], rest[2], g)) return 0.0;
  return sigma_max(deformation_gradient(g, deformed[0], deformed[1], deformed[2]));
}

// === CastObject ==================================================================================

struct CastObject::Impl {
  Mesh mesh;
  SpatialIndex index;
  Topology topology;
  std::vector<Vec3> face_normal, edge_normal, vertex_normal;  // pseudo-normals
  OrientedBox box;
  double diagonal = 0.0;
  explicit Impl(const Mesh& m) : mesh(m), index(m), topology(build_topology(m)) {}
};

CastObject::CastObject(const Mesh& object) {
  if (object.empty()) throw InputError("CastObject: the object mesh has no faces");
  impl_ = std::make_unique<Impl>(object);
  Impl& s = *impl_;
  const Topology& t = s.topology;
  // Closed, manifold, consistently oriented: every edge in two faces, once in each direction.
  std::vector<int> orientation(t.num_edges(), 0);
  for (int f = 0; f < object.num_faces(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int a = object.faces[f][k], b = object.faces[f][(k + 1) % 3];
      orientation[t.face_edges[f][k]] += a < b ? 1 : -1;
    }
  }
  for (int e = 0; e < t.num_edges(); ++e) {
    if (t.edge_valence(e) != 2 || orientation[e] != 0)
      throw InputError("CastObject: the object must be closed, manifold and consistently oriented (edge " +
                       std::to_string(t.edges[e][0]) + "-" + std::to_string(t.edges[e][1]) +
                       " is not); repair it first");
  }
  if (!(signed_volume(object) > 0.0))
    throw InputError("CastObject: the object is oriented inward (negative volume); repair it first");
  // Angle-weighted vertex and edge pseudo-normals (Bærentzen & Aanæs 2005, "Signed distance
  // computation using the angle weighted pseudonormal"): the sign of n·(p − c) at the closest point
  // c is the inside/outside sign for a closed manifold mesh, wherever on a face c lies.
  s.face_normal.resize(object.num_faces());
  s.edge_normal.assign(t.num_edges(), Vec3::Zero());
  s.vertex_normal.assign(object.num_vertices(), Vec3::Zero());
  for (int f = 0; f < object.num_faces(); ++f) {
    const Vec3 n = face_normal(object, f);
    s.face_normal[f] = n;
    for (int k = 0; k < 3; ++k) {
      s.edge_normal[t.face_edges[f][k]] += n;
      const Vec3& p = object.positions[object.faces[f][k]];
      const Vec3 e1 = object.positions[object.faces[f][(k + 1) % 3]] - p;
      const Vec3 e2 = object.positions[object.faces[f][(k + 2) % 3]] - p;
      const double angle = std::atan2(e1.cross(e2).norm(), e1.dot(e2));
      s.vertex_normal[object.faces[f][k]] += angle * n;
    }
  }
  for (Vec3& n : s.edge_normal) n.normalize();
  for (Vec3& n : s.vertex_normal) n.normalize();
  s.box = oriented_bounding_box(object);
  s.diagonal = fabkit::bounding_box(object).diagonal();
}

CastObject::~CastObject() = default;
CastObject::CastObject(CastObject&&) noexcept = default;
CastObject& CastObject::operator=(CastObject&&) noexcept = default;

const Mesh& CastObject::mesh() const { return impl_->mesh; }
double CastObject::diagonal() const { return impl_->diagonal; }
const OrientedBox& CastObject::bounding_box() const { return impl_->box; }

CastObject::Sample CastObject::sample(const Vec3& p) const { return sample(p, Sample{}); }

CastObject::Sample CastObject::sample(const Vec3& p, const Sample& hint) const {
  const Impl& s = *impl_;
  const ClosestPoint cp =
      hint.face >= 0 ? s.index.closest_point(p, ClosestPoint{hint.closest, hint.face, 0.0}) : s.index.closest_point(p);
  const Tri& tri = s.mesh.faces[cp.face];
  // Barycentric coordinates of the closest point (Ericson, Real-Time Collision Detection §3.4).
  const Vec3 a = s.mesh.positions[tri[0]], e0 = s.mesh.positions[tri[1]] - a,
             e1 = s.mesh.positions[tri[2]] - a, w = cp.point - a;
  const double d00 = e0.dot(e0), d01 = e0.dot(e1), d11 = e1.dot(e1), d20 = w.dot(e0), d21 = w.dot(e1);
  const double den = d00 * d11 - d01 * d01;
  double bary[3] = {1.0, 0.0, 0.0};
  if (den > 0.0) {
    bary[1] = (d11 * d20 - d01 * d21) / den;
    bary[2] = (d00 * d21 - d01 * d20) / den;
    bary[0] = 1.0 - bary[1] - bary[2];
  }
  constexpr double kTol = 1e-7;
  int zeros = 0, zero = -1, nonzero = -1;
  for (int k = 0; k < 3; ++k) {
    if (bary[k] < kTol) {
      ++zeros;
      zero = k;
    } else {
      nonzero = k;
    }
  }
  Vec3 pseudo;
  if (zeros >= 2) {
    pseudo = s.vertex_normal[tri[nonzero]];
  } else if (zeros == 1) {
    pseudo = s.edge_normal[s.topology.face_edges[cp.face][(zero + 1) % 3]];
  } else {
    pseudo = s.face_normal[cp.face];
  }
  Sample out;
  out.closest = cp.point;
  out.face = cp.face;
  const Vec3 diff = p - cp.point;
  const bool inside = pseudo.dot(diff) < 0.0;
  out.signed_distance = inside ? -cp.distance : cp.distance;
  out.normal = cp.distance > 1e-12 * s.diagonal ? Vec3((inside ? -diff : diff) / cp.distance) : pseudo;
  return out;
}

const char* to_string(ExtractionStatus status) {
  switch (status) {
    case ExtractionStatus::kExtracted:
      return "extracted";
    case ExtractionStatus::kAborted:
      return "aborted";
    case ExtractionStatus::kStuck:
      return "stuck";
  }
  return "?";
}

// === ExtractionSimulator =========================================================================

namespace {

struct StrainElement {
  std::array<int, 3> v{};
  Mat32 g = Mat32::Zero();
  double weight = 0.0;  // w_f = stretch weight × rest area
  bool valid = false;
};

// A point on a geodesic isoline, tracked through the simulation: (1 − t)·x_a + t·x_b.
struct IsoPoint {
  int a = 0, b = 0;
  double t = 0.0;
};

// Moving-force data of one connected part of the patch (thesis §4.2.1, Fig. 4.10).
struct MovingPart {
  std::vector<std::pair<int, int>> pairs;  // (point on l_i, corresponding point on l_{i+1})
  std::vector<int> vertices;               // V_k: the moving_fraction farthest from the border
  std::vector<double> ramp;                // intensity in [0, 1], linear in the border distance
  double spacing = 0.0;                    // isoline spacing (mm)
};

struct Plane {
  bool active = false;
  Vec3 point = Vec3::Zero(), normal = Vec3::Zero();  // half-space normal·(y − point) ≥ 0
};

// Cached closest-point query of one vertex; see Impl::surface_at.
struct Probe {
  bool valid = false;
  Vec3 at = Vec3::Zero();
  CastObject::Sample sample;
};

}  // namespace

struct ExtractionSimulator::Impl {
  struct RestPoint {  // an isoline point at rest (build time only)
    int id;           // index into iso_points
    Vec3 pos, dir;    // rest position, unit geodesic gradient
  };
  using Isolines = std::vector<std::vector<std::vector<RestPoint>>>;  // [part][level][point]

  const CastObject* object = nullptr;
  ShellSimOptions opt;
  double diag = 0.0;  // D (mm)
  Mesh rest;
  std::vector<int> object_vertex;
  std::vector<double> border_distance;
  std::vector<int> part_of;  // connected part of each vertex
  int n = 0;

  // Projective dynamics: constraint data and the pre-factored global matrix.
  Eigen::VectorXd mass;  // lumped rest area per vertex (mm²) = mass (density 1)
  std::vector<StrainElement> elements;
  SparseMatrix bend_op;         // S: rows = interior vertices, (S x)_i = (L x)_i / A_i (1/mm)
  SparseMatrix bend_rhs_op;     // Sᵀ W
  Eigen::VectorXd bend_weight;  // W_i = w_b · A_i
  Eigen::VectorXd bend_rest_norm;
  Eigen::MatrixXd bend_rest;
  Eigen::VectorXd contact_weight;
  SparseCholesky solver;

  // Moving forces: tracked isoline points and, per part, their pairs and V_k.
  std::vector<IsoPoint> iso_points;
  std::vector<MovingPart> parts;

  // State.
  Points x, v;
  std::vector<Probe> probes;
  std::vector<Plane> planes;
  Eigen::VectorXd face_max;
  double max_stretch = 1.0;
  int steps = 0;
  long long queries = 0;  // closest-point queries so far

  void build_patch(const std::vector<int>& patch_faces, const std::vector<std::array<int, 2>>& cut_edges);
  void build_system();
  void build_moving_forces();
  void choose_moving_vertices(const Eigen::VectorXd& g);
  Isolines sample_isolines(const Topology& topo, const Eigen::VectorXd& g, const std::vector<int>& border);
  void pair_isolines(const Isolines& lines);
  CastObject::Sample surface_at(int i, const Vec3& p, double near);
  ExternalForces compute_forces();
  double local_step(const Points& xk, const Points& s, Points& rhs) const;
  Eigen::VectorXd current_face_stretch() const;
  void record_stretch();
  void damp_velocities();
  bool is_extracted() const;
  bool hull_separated(const OrientedBox& box) const;
  Vec3 point(const IsoPoint& p) const {
    return (1.0 - p.t) * x.row(p.a).transpose() + p.t * x.row(p.b).transpose();
  }
};

// The piece's rest mesh. Without cut edges every object vertex of the patch is one piece vertex
// (first appearance in patch_faces order). A vertex on a cut edge gets one copy per fan: its
// incident patch faces joined across the patch edges at it that are shared by exactly two patch
// faces and are not cut (a slit, thesis Fig. 4.12–4.13: a kept cut with the same piece on both
// sides). So the piece opens along a slit that runs between two such vertices, while at a slit's
// inner tip (one cut edge around a closed fan) the fan stays whole and the vertex single.
void ExtractionSimulator::Impl::build_patch(const std::vector<int>& patch_faces,
                                            const std::vector<std::array<int, 2>>& cut_edges) {
  const Mesh& obj = object->mesh();
  if (patch_faces.empty()) throw InputError("ExtractionSimulator: the patch has no faces");
  const int nf = static_cast<int>(patch_faces.size());
  std::vector<char> used(obj.num_faces(), 0);
  for (int f : patch_faces) {
    if (f < 0 || f >= obj.num_faces())
      throw InputError("ExtractionSimulator: patch face " + std::to_string(f) + " out of range [0, " +
                       std::to_string(obj.num_faces()) + ")");
    if (used[f]) throw InputError("ExtractionSimulator: patch face " + std::to_string(f) + " repeated");
    used[f] = 1;
  }
  // Corner c = 3·i + k of patch face i; corners of the same object vertex in one fan share a root.
  UnionFind corners(3 * nf);
  const auto find = [&corners](int c) { return corners.find(c); };
  std::vector<char> on_cut(obj.num_vertices(), 0);
  std::vector<std::uint64_t> cut_keys;
  const auto key = [](int a, int b) {
    return (static_cast<std::uint64_t>(std::min(a, b)) << 32) | static_cast<std::uint32_t>(std::max(a, b));
  };
  for (const auto& [a, b] : cut_edges) {
    if (a < 0 || b < 0 || a >= obj.num_vertices() || b >= obj.num_vertices() || a == b)
      throw InputError("ExtractionSimulator: cut edge " + std::to_string(a) + "-" + std::to_string(b) +
                       " is not a pair of distinct object vertices");
    cut_keys.push_back(key(a, b));
  }
  std::sort(cut_keys.begin(), cut_keys.end());
  if (!cut_keys.empty()) {
    // Patch edges: (key, corner at the smaller vertex, corner at the larger), sorted by key.
    struct HalfEdge {
      std::uint64_t key;
      int lo, hi;
    };
    std::vector<HalfEdge> half;
    half.reserve(3 * nf);
    for (int i = 0; i < nf; ++i) {
      const Tri& t = obj.faces[patch_faces[i]];
      for (int k = 0; k < 3; ++k) {
        const int a = t[k], b = t[(k + 1) % 3], ka = 3 * i + k, kb = 3 * i + (k + 1) % 3;
        half.push_back({key(a, b), a < b ? ka : kb, a < b ? kb : ka});
      }
    }
    std::sort(half.begin(), half.end(), [](const HalfEdge& x, const HalfEdge& y) {
      return x.key < y.key || (x.key == y.key && x.lo < y.lo);
    });
    for (std::size_t j = 0; j < half.size();) {
      std::size_t end = j + 1;
      while (end < half.size() && half[end].key == half[j].key) ++end;
      const bool cut = std::binary_search(cut_keys.begin(), cut_keys.end(), half[j].key);
      if (end - j == 2 && !cut) {
        corners.unite(half[j].lo, half[j + 1].lo);
        corners.unite(half[j].hi, half[j + 1].hi);
      }
      if (end - j == 2 && cut) {
        on_cut[static_cast<int>(half[j].key >> 32)] = 1;
        on_cut[static_cast<int>(half[j].key & 0xffffffffu)] = 1;
      }
      j = end;
    }
  }
  // Vertices on no cut edge stay one vertex whatever their fans (as without cuts).
  std::vector<int> first_corner(obj.num_vertices(), -1);
  for (int c = 0; c < 3 * nf; ++c) {
    const int v = obj.faces[patch_faces[c / 3]][c % 3];
    if (on_cut[v]) continue;
    if (first_corner[v] < 0)
      first_corner[v] = c;
    else
      corners.unite(c, first_corner[v]);
  }
  std::vector<int> local(3 * nf, -1);  // per corner root
  for (int i = 0; i < nf; ++i) {
    const int f = patch_faces[i];
    Tri t;
    for (int k = 0; k < 3; ++k) {
      int& l = local[find(3 * i + k)];
      if (l < 0) {
        l = rest.num_vertices();
        rest.positions.push_back(obj.positions[obj.faces[f][k]]);
        object_vertex.push_back(obj.faces[f][k]);
      }
      t[k] = l;
    }
    rest.faces.push_back(t);
  }
  n = rest.num_vertices();
}

void ExtractionSimulator::Impl::build_system() {
  const double d2 = diag * diag;
  const SparseMatrix m = lumped_mass_matrix(rest);
  mass = m.diagonal();
  const double mean_mass = mass.sum() / n;
  for (int i = 0; i < n; ++i) mass[i] = std::max(mass[i], 1e-9 * mean_mass);  // isolated by degenerate faces

  std::vector<Eigen::Triplet<double>> trip;
  for (int i = 0; i < n; ++i) trip.emplace_back(i, i, mass[i]);  // M/h², h = 1
  // Strain: w_f/2 ‖F − T‖², F = Σ x_k G_k ⇒ matrix w_f G Gᵀ per coordinate ([BML⁺14] strain).
  elements.resize(rest.num_faces());
  for (int f = 0; f < rest.num_faces(); ++f) {
    StrainElement& el = elements[f];
    el.v = rest.faces[f];
    el.valid =
        gradient_operator(rest.positions[el.v[0]], rest.positions[el.v[1]], rest.positions[el.v[2]], el.g);
    if (!el.valid) continue;
    el.weight = opt.stretch_stiffness * d2 * face_area(rest, f);
    const Eigen::Matrix3d k = el.weight * el.g * el.g.transpose();
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) trip.emplace_back(el.v[r], el.v[c], k(r, c));
  }
  // Bending: per interior vertex, w_b A_i/2 ‖(L x)_i / A_i − p_i‖², p_i on the sphere of the rest
  // mean-curvature-vector magnitude ([BML⁺14] bending; cotan L and lumped A_i of core/operators).
  // Border vertices are left out: there L x is not a curvature (it has an in-plane part).
  const Topology topo = build_topology(rest);
  std::vector<char> on_border(n, 0);
  for (int e = 0; e < topo.num_edges(); ++e)
    if (topo.edge_valence(e) != 2) on_border[topo.edges[e][0]] = on_border[topo.edges[e][1]] = 1;
  std::vector<int> interior;
  for (int i = 0; i < n; ++i)
    if (!on_border[i]) interior.push_back(i);
  const SparseMatrix lap = cotan_laplacian(rest);
  std::vector<Eigen::Triplet<double>> sel;
  bend_weight.resize(static_cast<int>(interior.size()));
  for (int r = 0; r < static_cast<int>(interior.size()); ++r) {
    sel.emplace_back(r, interior[r], 1.0 / mass[interior[r]]);
    bend_weight[r] = opt.bending_stiffness * d2 * d2 * mass[interior[r]];
  }
  SparseMatrix select(static_cast<int>(interior.size()), n);
  select.setFromTriplets(sel.begin(), sel.end());
  bend_op = select * lap;
  bend_rhs_op = SparseMatrix(bend_op.transpose()) * bend_weight.asDiagonal();
  const SparseMatrix bend_matrix = bend_rhs_op * bend_op;
  Points xr(n, 3);
  for (int i = 0; i < n; ++i) xr.row(i) = rest.positions[i].transpose();
  bend_rest = bend_op * xr;
  bend_rest_norm = bend_rest.rowwise().norm();

  SparseMatrix a(n, n);
  a.setFromTriplets(trip.begin(), trip.end());
  a += bend_matrix;
  // Contact: a fixed weight per vertex, a multiple of its own diagonal, so that the contact pull
  // matches the vertex's elastic coupling whatever the mesh resolution.
  contact_weight = opt.contact_stiffness * a.diagonal();
  SparseMatrix c(n, n);
  std::vector<Eigen::Triplet<double>> ct;
  for (int i = 0; i < n; ++i) ct.emplace_back(i, i, contact_weight[i]);
  c.setFromTriplets(ct.begin(), ct.end());
  a += c;
  solver.factor(a);
}

namespace {

// Connected parts of a mesh (through shared vertices): part id per vertex, ids in order of first
// appearance.
std::vector<int> connected_parts(const Mesh& mesh, int& count) {
  const int n = mesh.num_vertices();
  UnionFind groups(n);
  for (const Tri& t : mesh.faces) {
    groups.unite(t[1], t[0]);
    groups.unite(t[2], t[0]);
  }
  std::vector<int> id_of_root(n, -1), part(n);
  count = 0;
  for (int i = 0; i < n; ++i) {
    int& id = id_of_root[groups.find(i)];
    if (id < 0) id = count++;
    part[i] = id;
  }
  return part;
}

}  // namespace

// Thesis §4.2.1 "Moving Forces" (Fig. 4.10), all at rest: the geodesic distance g from the border,
// per connected part the set V_k and its intensity ramp, the isolines and their point pairs.
void ExtractionSimulator::Impl::build_moving_forces() {
  const Topology topo = build_topology(rest);
  std::vector<int> border;
  std::vector<char> on_border(n, 0);
  for (int e = 0; e < topo.num_edges(); ++e)
    if (topo.is_boundary_edge(e)) on_border[topo.edges[e][0]] = on_border[topo.edges[e][1]] = 1;
  for (int i = 0; i < n; ++i)
    if (on_border[i]) border.push_back(i);
  if (border.empty())
    throw InputError("ExtractionSimulator: the patch has no border (a closed piece cannot be extracted)");
  int count = 0;
  part_of = connected_parts(rest, count);
  parts.assign(count, MovingPart{});

  const Eigen::VectorXd g = HeatGeodesicSolver(rest).distance(border);
  border_distance.assign(g.data(), g.data() + n);
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(g[i]))
      throw InputError(
          "ExtractionSimulator: a connected part of the patch has no border "
          "(a closed piece cannot be extracted)");
  choose_moving_vertices(g);
  pair_isolines(sample_isolines(topo, g, border));
}

// V_k: the moving_fraction of each part's vertices farthest from the border; intensity linear in g
// from 0 on the border of V_k (its smallest distance) to 1 on the farthest vertex.
void ExtractionSimulator::Impl::choose_moving_vertices(const Eigen::VectorXd& g) {
  std::vector<std::vector<int>> verts(parts.size());
  for (int i = 0; i < n; ++i) verts[part_of[i]].push_back(i);
  for (std::size_t pk = 0; pk < parts.size(); ++pk) {
    std::vector<int>& vs = verts[pk];
    std::sort(vs.begin(), vs.end(), [&](int a, int b) { return g[a] > g[b] || (g[a] == g[b] && a < b); });
    const double gmax = g[vs.front()];
    const int count = std::max(1, static_cast<int>(std::ceil(opt.moving_fraction * vs.size())));
    const double gthr = g[vs[count - 1]];
    MovingPart& part = parts[pk];
    for (int k = 0; k < count; ++k) {
      part.vertices.push_back(vs[k]);
      part.ramp.push_back(gmax > gthr ? (g[vs[k]] - gthr) / (gmax - gthr) : 1.0);
    }
    // Isolines every isoline_spacing·D (1/20 of the diagonal); a part too narrow for two gets them
    // gmax/2 apart (our choice: the thesis does not say what a small piece does).
    part.spacing = std::min(opt.isoline_spacing * diag, 0.5 * gmax);
  }
}

// Isoline points per part and level: l_0 = the border vertices, l_i (i ≥ 1) = the crossings of the
// level i·spacing with the mesh edges (on a uniformly remeshed patch these are regularly spaced, as
// the thesis asks). Each point keeps its rest position and the unit geodesic gradient there (mean
// over the faces of its edge or vertex).
ExtractionSimulator::Impl::Isolines ExtractionSimulator::Impl::sample_isolines(
    const Topology& topo, const Eigen::VectorXd& g, const std::vector<int>& border) {
  const Eigen::VectorXd grad = face_gradient(rest) * g;  // 3 rows per face
  auto face_grad = [&](int f) { return Vec3(grad[3 * f], grad[3 * f + 1], grad[3 * f + 2]); };
  Isolines lines(parts.size());
  auto add_point = [&](int pk, int level, const IsoPoint& ip, const Vec3& dir) {
    auto& l = lines[pk];
    if (static_cast<int>(l.size()) <= level) l.resize(level + 1);
    const Vec3 pos = (1.0 - ip.t) * rest.positions[ip.a] + ip.t * rest.positions[ip.b];
    const double dn = dir.norm();
    l[level].push_back({static_cast<int>(iso_points.size()), pos, dn > 0.0 ? Vec3(dir / dn) : Vec3::Zero()});
    iso_points.push_back(ip);
  };
  for (int b : border) {
    Vec3 dir = Vec3::Zero();
    for (int k = topo.vertex_face_offsets[b]; k < topo.vertex_face_offsets[b + 1]; ++k)
      dir += face_grad(topo.vertex_face_list[k]);
    add_point(part_of[b], 0, {b, b, 0.0}, dir);
  }
  for (int e = 0; e < topo.num_edges(); ++e) {
    const int a = topo.edges[e][0], b = topo.edges[e][1];
    const int pk = part_of[a];
    const double h = parts[pk].spacing;
    if (!(h > 0.0)) continue;
    const double ga = g[a], gb = g[b];
    const double lo = std::min(ga, gb), hi = std::max(ga, gb);
    Vec3 dir = Vec3::Zero();
    for (int k = topo.edge_face_offsets[e]; k < topo.edge_face_offsets[e + 1]; ++k)
      dir += face_grad(topo.edge_face_list[k]);
    // Levels ℓ = i·h, i ≥ 1, with lo < ℓ ≤ hi.
    for (int i = std::max(1, static_cast<int>(std::floor(lo / h)) + 1); i * h <= hi; ++i)
      if (i * h > lo) add_point(pk, i, {a, b, (i * h - ga) / (gb - ga)}, dir);
  }
  return lines;
}

// Pairs p_j^i → p_j^{i+1}: each point of l_i with the point of l_{i+1} nearest to
// p + spacing·∇g/|∇g| (our reading of "the corresponding point closest on l_{i+1} along the
// geodesic gradient direction", measured at rest; brute force, once per simulation).
void ExtractionSimulator::Impl::pair_isolines(const Isolines& lines) {
  for (std::size_t pk = 0; pk < parts.size(); ++pk) {
    const auto& l = lines[pk];
    for (std::size_t i = 0; i + 1 < l.size(); ++i) {
      if (l[i + 1].empty()) continue;
      for (const RestPoint& p : l[i]) {
        const Vec3 target = p.pos + parts[pk].spacing * p.dir;
        double best = kInf;
        int best_id = -1;
        for (const RestPoint& q : l[i + 1]) {
          const double d = (q.pos - target).squaredNorm();
          if (d < best) {
            best = d;
            best_id = q.id;
          }
        }
        parts[pk].pairs.emplace_back(p.id, best_id);
      }
    }
  }
}

// Closest-point query of vertex i at p, served from its cache when that is provably good enough.
// The distance is 1-Lipschitz, so after moving δ from a query at distance d the vertex is still
// outside at ≥ d − δ. Fresh query when (a) it may be within `near` (contact planes, inside test),
// or (b) it may feel the detaching force and moved more than half its distance (the force then
// uses the cached closest point: direction (p − c)/|p − c|, distance |p − c| ≥ the true one).
CastObject::Sample ExtractionSimulator::Impl::surface_at(int i, const Vec3& p, double near) {
  Probe& pr = probes[i];
  if (pr.valid) {
    const double moved = (p - pr.at).norm();
    if (moved <= 1e-12 * diag) return pr.sample;
    const double d = pr.sample.signed_distance;
    const double lower = d - moved;
    if (d > 0.0 && lower > near && lower > 0.0) {
      if (lower >= opt.detaching_range * diag) return {lower, pr.sample.closest, pr.sample.normal};
      if (moved <= 0.5 * d) {
        const Vec3 diff = p - pr.sample.closest;
        const double len = diff.norm();
        return {len, pr.sample.closest, diff / len};
      }
    }
  }
  pr.sample = pr.valid ? object->sample(p, pr.sample) : object->sample(p);
  pr.valid = true;
  pr.at = p;
  ++queries;
  return pr.sample;
}

ExternalForces ExtractionSimulator::Impl::compute_forces() {
  ExternalForces f;
  f.detaching.assign(n, Vec3::Zero());
  f.moving.assign(n, Vec3::Zero());
  // Detaching force (thesis §4.2.1, Fig. 4.9): away from the object along the distance gradient,
  // |F| = a_D·max(0, 1 − d/(D/3)). The thesis's "negative gradient of the distance field" points
  // away from the surface only for a distance that grows inwards; we use the outward direction,
  // which is what the text means ("pushes the mold piece away from the object surface").
  const double range = opt.detaching_range * diag, amax = opt.detaching_acceleration * diag;
  if (amax > 0.0) {
    for (int i = 0; i < n; ++i) {
      const CastObject::Sample s = surface_at(i, x.row(i).transpose(), 0.0);
      const double d = std::max(0.0, s.signed_distance);
      if (d < range) f.detaching[i] = amax * (1.0 - d / range) * s.normal;
    }
  }
  // Moving forces (thesis §4.2.1, Fig. 4.10): τ = the rigid transform best matching the tracked
  // point pairs p_j^i → p_j^{i+1}; on V_k the force has direction τ(v) − v and intensity growing
  // linearly with the border distance. A near-identity τ (a flat piece, whose isolines contract
  // in-plane) would give a direction of pure noise, so |τ(v) − v| below a tenth of the spacing
  // scales the force down instead of being normalized (our choice).
  const double mmax = opt.moving_acceleration * diag;
  if (mmax > 0.0) {
    std::vector<Vec3> src, dst;
    for (const MovingPart& part : parts) {
      if (part.pairs.empty()) continue;
      src.clear();
      dst.clear();
      for (const auto& [a, b] : part.pairs) {
        src.push_back(point(iso_points[a]));
        dst.push_back(point(iso_points[b]));
      }
      Eigen::Matrix3d rot;
      Vec3 trans;
      kabsch(src, dst, rot, trans);
      for (std::size_t k = 0; k < part.vertices.size(); ++k) {
        const int vi = part.vertices[k];
        const Vec3 p = x.row(vi).transpose();
        const Vec3 disp = rot * p + trans - p;
        f.moving[vi] = mmax * part.ramp[k] * disp / std::max(disp.norm(), 0.1 * part.spacing);
      }
    }
  }
  return f;
}

// Local step at xk (projections of all constraints) and the global right-hand side
//   M s + Σ_f w_f G_f T_fᵀ + Sᵀ W P + W_c P_c;
// returns the PD energy at xk (minimum over the projections, momentum included).
double ExtractionSimulator::Impl::local_step(const Points& xk, const Points& s, Points& rhs) const {
  double energy = 0.0;
  rhs = mass.asDiagonal() * s;
  for (int i = 0; i < n; ++i) energy += 0.5 * mass[i] * (xk.row(i) - s.row(i)).squaredNorm();
  const double lo = opt.strain_limit_min, hi = opt.strain_limit_max;
  const double* xp = xk.data();
  double* rp = rhs.data();
  for (const StrainElement& el : elements) {
    if (!el.valid) continue;
    const Mat32 f = deformation_gradient(el.g, Eigen::Map<const Vec3>(xp + 3 * el.v[0]),
                                         Eigen::Map<const Vec3>(xp + 3 * el.v[1]),
                                         Eigen::Map<const Vec3>(xp + 3 * el.v[2]));
    const Mat32 t = project_strain(f, lo, hi);
    energy += 0.5 * el.weight * (f - t).squaredNorm();
    const Eigen::Matrix3d contrib = el.weight * el.g * t.transpose();  // rows: the 3 vertices
    for (int k = 0; k < 3; ++k) Eigen::Map<Vec3>(rp + 3 * el.v[k]) += contrib.row(k).transpose();
  }
  if (bend_op.rows() > 0) {
    Points b = bend_op * xk;
    for (int r = 0; r < b.rows(); ++r) {
      const double len = b.row(r).norm();
      // Closest point on the sphere of radius |rest|: rescale; at 0 any point is, take the rest one.
      const Eigen::RowVector3d p =
          len > 1e-300 ? Eigen::RowVector3d(b.row(r) * (bend_rest_norm[r] / len)) : bend_rest.row(r);
      energy += 0.5 * bend_weight[r] * (b.row(r) - p).squaredNorm();
      b.row(r) = p;
    }
    rhs += bend_rhs_op * b;
  }
  for (int i = 0; i < n; ++i) {
    Eigen::RowVector3d p = xk.row(i);
    const Plane& pl = planes[i];
    if (pl.active) {
      const double depth = pl.normal.dot(p.transpose() - pl.point);
      if (depth < 0.0) {
        p -= depth * pl.normal.transpose();
        energy += 0.5 * contact_weight[i] * depth * depth;
      }
    }
    rhs.row(i) += contact_weight[i] * p;
  }
  return energy;
}

Eigen::VectorXd ExtractionSimulator::Impl::current_face_stretch() const {
  Eigen::VectorXd s = Eigen::VectorXd::Ones(static_cast<int>(elements.size()));
  for (int f = 0; f < static_cast<int>(elements.size()); ++f) {
    const StrainElement& el = elements[f];
    if (!el.valid) continue;  // degenerate rest face: no measure, reported as 1
    s[f] = sigma_max(deformation_gradient(el.g, x.row(el.v[0]).transpose(), x.row(el.v[1]).transpose(),
                                          x.row(el.v[2]).transpose()));
  }
  return s;
}

void ExtractionSimulator::Impl::record_stretch() {
  const Eigen::VectorXd s = current_face_stretch();
  face_max = face_max.cwiseMax(s);
  max_stretch = std::max(max_stretch, s.size() > 0 ? s.maxCoeff() : 1.0);
}

// Damping of Müller, Heidelberger, Hennix, Ratcliff 2007 ("Position Based Dynamics" §3.5): per
// connected part, the velocity's rigid part v_cm + ω × r (ω = I⁻¹ L) is kept and the rest scaled by
// 1 − damping; then the whole velocity by 1 − drag.
void ExtractionSimulator::Impl::damp_velocities() {
  if (opt.damping > 0.0) {
    const int np = static_cast<int>(parts.size());
    std::vector<double> m(np, 0.0);
    std::vector<Vec3> xc(np, Vec3::Zero()), vc(np, Vec3::Zero()), ang(np, Vec3::Zero());
    std::vector<Eigen::Matrix3d> inertia(np, Eigen::Matrix3d::Zero());
    for (int i = 0; i < n; ++i) {
      const int p = part_of[i];
      m[p] += mass[i];
      xc[p] += mass[i] * x.row(i).transpose();
      vc[p] += mass[i] * v.row(i).transpose();
    }
    for (int p = 0; p < np; ++p) {
      xc[p] /= m[p];
      vc[p] /= m[p];
    }
    for (int i = 0; i < n; ++i) {
      const int p = part_of[i];
      const Vec3 r = x.row(i).transpose() - xc[p];
      ang[p] += mass[i] * r.cross(Vec3(v.row(i).transpose()));
      inertia[p] += mass[i] * (r.squaredNorm() * Eigen::Matrix3d::Identity() - r * r.transpose());
    }
    std::vector<Vec3> omega(np);
    for (int p = 0; p < np; ++p)  // least squares: a degenerate (collinear) part has a singular I
      omega[p] = inertia[p].jacobiSvd(Eigen::ComputeFullU | Eigen::ComputeFullV).solve(ang[p]);
    for (int i = 0; i < n; ++i) {
      const int p = part_of[i];
      const Vec3 r = x.row(i).transpose() - xc[p];
      const Vec3 rigid = vc[p] + omega[p].cross(r);
      v.row(i) += opt.damping * (rigid.transpose() - v.row(i));
    }
  }
  v *= 1.0 - opt.drag;
}

// Extraction test. The thesis's "the intersection between the mold and the cast object's oriented
// bounding box is zero" (§4.2.1) is necessary but, taken literally, not sufficient: a lid over a
// box (the object touching its own box on five sides) leaves the box after the first push outward
// while still enclosing it. We require in addition that a plane separates the convex hull of the
// piece from the box, i.e. the piece can move away along that plane's normal without touching it.
bool ExtractionSimulator::Impl::is_extracted() const {
  // A hair larger than the object's box, so that roundoff cannot call a piece lying on a flat
  // face of the box extracted before it moved.
  OrientedBox box = object->bounding_box();
  box.half_extents.array() += 1e-7 * diag;
  for (int i = 0; i < n; ++i)
    if (box.contains(x.row(i).transpose())) return false;
  for (const Tri& t : rest.faces)
    if (box.intersects_triangle(x.row(t[0]).transpose(), x.row(t[1]).transpose(), x.row(t[2]).transpose()))
      return false;
  return hull_separated(box);
}

// Gilbert's algorithm (Gilbert 1966; the iteration under GJK, Gilbert, Johnson, Keerthi 1988) on
// K = hull(piece) − box: v ∈ K moves to the point of [v, s] nearest the origin, s = the support
// point of K towards −v. min_K v·k = v·s > 0 certifies a separating plane (normal v). Touching or
// overlapping sets never produce the certificate; they are reported as not separated when v stalls
// near the origin or after the iteration budget (conservative: the piece is simply moved on).
bool ExtractionSimulator::Impl::hull_separated(const OrientedBox& box) const {
  auto support = [&](const Vec3& d) {  // argmin over K of d·k
    int best = 0;
    double best_dot = kInf;
    for (int i = 0; i < n; ++i) {
      const double t = d.dot(x.row(i).transpose());
      if (t < best_dot) {
        best_dot = t;
        best = i;
      }
    }
    Vec3 corner = box.center;
    for (int k = 0; k < 3; ++k)
      corner += (d.dot(box.axes.col(k)) > 0.0 ? 1.0 : -1.0) * box.half_extents[k] * box.axes.col(k);
    return Vec3(x.row(best).transpose() - corner);
  };
  // Cheap certificates first: the box axes and the direction from the box to the piece's centroid
  // (a piece pulled off a face of the box is separated along that face's normal).
  Vec3 centroid = Vec3::Zero();
  for (int i = 0; i < n; ++i) centroid += x.row(i).transpose();
  centroid /= n;
  Vec3 v = centroid - box.center;
  for (const Vec3& dir : {Vec3(box.axes.col(0)), Vec3(box.axes.col(1)), Vec3(box.axes.col(2)), v})
    for (const double sign : {1.0, -1.0})
      if (dir.dot(support(sign * dir)) * sign > 0.0) return true;
  for (int it = 0; it < 200; ++it) {
    const Vec3 s = support(v);
    if (v.dot(s) > 0.0) return true;
    const Vec3 d = s - v;
    const double dd = d.squaredNorm();
    if (!(dd > 0.0)) return false;
    v += std::clamp(-v.dot(d) / dd, 0.0, 1.0) * d;
    if (v.norm() < 1e-9 * diag) return false;
  }
  return false;
}

ExtractionSimulator::ExtractionSimulator(const CastObject& object, const std::vector<int>& patch_faces,
                                         const ShellSimOptions& options,
                                         const std::vector<std::array<int, 2>>& cut_edges)
    : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  if (options.iterations < 1) throw InputError("ShellSimOptions: iterations must be >= 1");
  if (!(options.damping >= 0.0 && options.damping < 1.0) || !(options.drag >= 0.0 && options.drag < 1.0))
    throw InputError("ShellSimOptions: damping and drag must be in [0, 1)");
  if (!(options.strain_limit_min > 0.0 && options.strain_limit_min <= options.strain_limit_max))
    throw InputError("ShellSimOptions: need 0 < strain_limit_min <= strain_limit_max");
  if (!(options.stretch_stiffness > 0.0) || !(options.bending_stiffness >= 0.0) ||
      !(options.contact_stiffness > 0.0) || !(options.detaching_range > 0.0) ||
      !(options.isoline_spacing > 0.0) || !(options.moving_fraction > 0.0 && options.moving_fraction <= 1.0))
    throw InputError("ShellSimOptions: stiffnesses, ranges and fractions must be positive (fraction <= 1)");
  s.object = &object;
  s.opt = options;
  s.diag = object.diagonal();
  s.build_patch(patch_faces, cut_edges);
  s.build_moving_forces();
  s.build_system();
  s.x.resize(s.n, 3);
  for (int i = 0; i < s.n; ++i) s.x.row(i) = s.rest.positions[i].transpose();
  s.v = Eigen::MatrixXd::Zero(s.n, 3);
  s.probes.assign(s.n, Probe{});
  s.planes.assign(s.n, Plane{});
  s.face_max = Eigen::VectorXd::Ones(s.rest.num_faces());
  s.record_stretch();
}

ExtractionSimulator::~ExtractionSimulator() = default;
ExtractionSimulator::ExtractionSimulator(ExtractionSimulator&&) noexcept = default;
ExtractionSimulator& ExtractionSimulator::operator=(ExtractionSimulator&&) noexcept = default;

const Mesh& ExtractionSimulator::rest_mesh() const { return impl_->rest; }
const std::vector<int>& ExtractionSimulator::object_vertex() const { return impl_->object_vertex; }
const std::vector<double>& ExtractionSimulator::border_distance() const { return impl_->border_distance; }

std::vector<Vec3> ExtractionSimulator::positions() const {
  std::vector<Vec3> p(impl_->n);
  for (int i = 0; i < impl_->n; ++i) p[i] = impl_->x.row(i).transpose();
  return p;
}

void ExtractionSimulator::set_state(const std::vector<Vec3>& positions, const std::vector<Vec3>& velocities) {
  Impl& s = *impl_;
  if (static_cast<int>(positions.size()) != s.n ||
      (!velocities.empty() && static_cast<int>(velocities.size()) != s.n))
    throw InputError("ExtractionSimulator::set_state: expected " + std::to_string(s.n) +
                     " positions (and velocities)");
  for (int i = 0; i < s.n; ++i) {
    s.x.row(i) = positions[i].transpose();
    s.v.row(i) =
        velocities.empty() ? Eigen::RowVector3d::Zero() : Eigen::RowVector3d(velocities[i].transpose());
  }
}

ExternalForces ExtractionSimulator::forces() const { return impl_->compute_forces(); }

std::vector<double> ExtractionSimulator::face_stretch() const {
  const Eigen::VectorXd s = impl_->current_face_stretch();
  return {s.data(), s.data() + s.size()};
}

bool ExtractionSimulator::extracted() const { return impl_->is_extracted(); }

StepReport ExtractionSimulator::step(bool record_energy) {
  Impl& s = *impl_;
  StepReport report;
  const long long queries_before = s.queries;
  const ExternalForces f = s.compute_forces();
  // Implicit Euler prediction s = q + h v + h² M⁻¹ f with h = 1, forces as accelerations
  // ([BML⁺14], implicit Euler solver: s_n = q_n + h v_n + h² M⁻¹ f_ext).
  s.damp_velocities();
  Points pred = s.x + s.v;
  for (int i = 0; i < s.n; ++i) pred.row(i) += (f.detaching[i] + f.moving[i]).transpose();
  // Contact planes for this step: a vertex within the margin plus twice its predicted motion may
  // touch the object during the step ("dynamic plane constraints", thesis §4.2.1).
  for (int i = 0; i < s.n; ++i) {
    const double near = s.opt.contact_margin * s.diag + 2.0 * (pred.row(i) - s.x.row(i)).norm();
    const CastObject::Sample smp = s.surface_at(i, s.x.row(i).transpose(), near);
    Plane& pl = s.planes[i];
    pl.active = smp.signed_distance < near;
    if (pl.active) {
      pl.point = smp.closest;
      pl.normal = smp.normal;
      ++report.contacts;
    }
  }
  // Local–global iterations ([BML⁺14]), started at the prediction s (as in the paper).
  Points xk = pred, rhs;
  Eigen::MatrixXd rhs_cols(s.n, 3);
  for (int it = 0; it < s.opt.iterations; ++it) {
    const double e = s.local_step(xk, pred, rhs);
    if (record_energy) report.energies.push_back(e);
    rhs_cols = rhs;
    xk = s.solver.solve(rhs_cols);
  }
  if (record_energy) report.energies.push_back(s.local_step(xk, pred, rhs));
  const Points old = s.x;
  s.x = xk;
  // Never end a step inside: put such vertices back on the surface (position-based correction).
  for (int i = 0; i < s.n; ++i) {
    const CastObject::Sample smp = s.surface_at(i, s.x.row(i).transpose(), 0.0);
    if (smp.signed_distance < 0.0) {
      s.x.row(i) = smp.closest.transpose();
      ++report.projected_out;
    }
  }
  s.v = s.x - old;  // h = 1
  ++s.steps;
  report.queries = static_cast<int>(s.queries - queries_before);
  s.record_stretch();
  return report;
}

ExtractionResult ExtractionSimulator::run() {
  Impl& s = *impl_;
  const auto t0 = std::chrono::steady_clock::now();
  ExtractionResult r;
  const int every = s.opt.record_every;
  if (every > 0) r.trajectory.push_back(positions());
  while (true) {
    if (s.max_stretch > s.opt.abort_stretch) {
      r.status = ExtractionStatus::kAborted;
      break;
    }
    if (s.is_extracted()) {
      r.status = ExtractionStatus::kExtracted;
      break;
    }
    if (s.steps >= s.opt.max_steps) {
      r.status = ExtractionStatus::kStuck;
      break;
    }
    step();
    if (every > 0 && s.steps % every == 0) r.trajectory.push_back(positions());
  }
  r.steps = s.steps;
  r.max_stretch = s.max_stretch;
  r.face_max_stretch.assign(s.face_max.data(), s.face_max.data() + s.face_max.size());
  r.final_positions = positions();
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

ExtractionResult simulate_extraction(const CastObject& object, const std::vector<int>& patch_faces,
                                     const ShellSimOptions& options,
                                     const std::vector<std::array<int, 2>>& cut_edges) {
  ExtractionSimulator sim(object, patch_faces, options, cut_edges);
  return sim.run();
}

}  // namespace fabkit::flexmold
