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

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <string>

#include "core/error.h"
#include "core/operators.h"
#include "core/oriented_box.h"
#include "core/spatial.h"
#include "core/union_find.h"
#include "flexmold/shell_sim_impl.h"

namespace fabkit::flexmold {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

}  // namespace

double max_principal_stretch(const std::array<Vec3, 3>& rest, const std::array<Vec3, 3>& deformed) {
  Mat32 g;
  if (!gradient_operator(rest[0], rest[1], rest[2], g)) return 0.0;
  return sigma_max(deformation_gradient(g, deformed[0], deformed[1], deformed[2]));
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
