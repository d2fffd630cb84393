#include "core/field/cross_field.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <complex>
#include <fstream>
#include <numbers>
#include <numeric>
#include <string_view>

#include "core/error.h"
#include "core/sparse.h"
#include "core/union_find.h"

namespace fabkit {

namespace {

using Complex = std::complex<double>;
constexpr double kQuarter = 0.5 * std::numbers::pi;

// Diagonal shift that keeps the system SPD on components without anisotropy or constraints
// (their connection Laplacian can be singular, e.g. a flat patch); small against the O(1)
// diagonal so it does not bias anchored components.
constexpr double kShift = 1e-10;
// λ Σ a_f below this anchors nothing: such a component gets the smoothest field instead.
constexpr double kMinAnchor = 1e-6;
constexpr int kMaxPowerIterations = 40;

// Orthonormal tangent frame per face: e1 along the first edge, e2 = n × e1.
struct FaceFrames {
  std::vector<Vec3> normal, e1, e2;
  // angle[f][k]: angle in f's frame of edge face_edges[f][k], oriented canonically
  // (edges[e][0] -> edges[e][1]). Computed once per (face, edge) so that reversing an edge is
  // exactly +π and per-vertex holonomies stay exact multiples of 2π away from the defect.
  std::vector<std::array<double, 3>> angle;
};

FaceFrames face_frames(const Mesh& mesh, const Topology& topo) {
  const int nf = mesh.num_faces();
  FaceFrames fr;
  fr.normal = face_plane_normals(mesh, topo);
  fr.e1.resize(nf);
  fr.e2.resize(nf);
  fr.angle.resize(nf);
  for (int f = 0; f < nf; ++f) {
    const Tri& t = mesh.faces[f];
    const Vec3& n = fr.normal[f];
    Vec3 e1 = Vec3::Zero();
    for (int k = 0; k < 3 && e1.norm() == 0; ++k) {
      Vec3 d = mesh.positions[t[(k + 1) % 3]] - mesh.positions[t[k]];
      d -= n.dot(d) * n;
      if (d.norm() > 0) e1 = d.normalized();
    }
    if (e1.norm() == 0) {  // all edges zero or normal to the plane: any tangent will do
      int axis = 0;
      n.cwiseAbs().minCoeff(&axis);
      e1 = n.cross(Vec3::Unit(axis)).normalized();
    }
    fr.e1[f] = e1;
    fr.e2[f] = n.cross(e1);
    for (int k = 0; k < 3; ++k) {
      const auto& [a, b] = topo.edges[topo.face_edges[f][k]];
      const Vec3 d = mesh.positions[b] - mesh.positions[a];
      fr.angle[f][k] = std::atan2(d.dot(fr.e2[f]), d.dot(fr.e1[f]));
    }
  }
  return fr;
}

double angle_in_frame(const FaceFrames& fr, int f, const Vec3& d) {
  return std::atan2(d.dot(fr.e2[f]), d.dot(fr.e1[f]));
}

// A dual edge across which the field is compared: faces f and g share edge e with opposite
// orientations, and an angle α in f's frame is the angle α + rho in g's (discrete Levi-Civita).
struct Coupling {
  int f = -1, g = -1;
  double rho = 0.0;
};

int corner_of_edge(const Topology& topo, int f, int e) {
  for (int k = 0; k < 3; ++k)
    if (topo.face_edges[f][k] == e) return k;
  return -1;
}

// coupling_of_edge[e] = index into the returned list, or -1.
std::vector<Coupling> couplings(const Mesh& mesh, const Topology& topo, const FaceFrames& fr,
                                std::vector<int>& coupling_of_edge) {
  std::vector<Coupling> out;
  coupling_of_edge.assign(topo.num_edges(), -1);
  for (int e = 0; e < topo.num_edges(); ++e) {
    if (topo.edge_valence(e) != 2) continue;
    const int f = topo.edge_face_list[topo.edge_face_offsets[e]];
    const int g = topo.edge_face_list[topo.edge_face_offsets[e] + 1];
    if (f == g) continue;
    const int kf = corner_of_edge(topo, f, e);
    const int kg = corner_of_edge(topo, g, e);
    const bool f_forward = mesh.faces[f][kf] == topo.edges[e][0];
    const bool g_forward = mesh.faces[g][kg] == topo.edges[e][0];
    if (f_forward == g_forward) continue;  // inconsistent orientation: no meaningful transport
    coupling_of_edge[e] = static_cast<int>(out.size());
    out.push_back({f, g, fr.angle[g][kg] - fr.angle[f][kf]});
  }
  return out;
}

// Anisotropy weight a_f ∈ [0,1]: |κ1−κ2| relative to the mesh's 95th percentile (so the
// strongest features saturate), times |κ1−κ2| / (|κ1|+|κ2|), which is ~0 on umbilic regions
// such as a sphere even where the absolute anisotropy is not small.
std::vector<double> anisotropy(const Mesh& mesh, const PrincipalCurvatures& pc) {
  const int nf = mesh.num_faces();
  std::vector<double> d(nf);
  for (int f = 0; f < nf; ++f) d[f] = pc.kappa_max[f] - pc.kappa_min[f];
  std::vector<double> sorted = d;
  const auto p95 = sorted.begin() + (95 * static_cast<std::ptrdiff_t>(nf - 1)) / 100;
  std::nth_element(sorted.begin(), p95, sorted.end());
  // Curvatures below a millionth of 1/size are rounding noise of flat regions. Size from the
  // area, not the bounding box, so that a rotated mesh gets the same weights.
  double area = 0.0;
  for (int f = 0; f < nf; ++f) area += face_area(mesh, f);
  const double floor = 1e-6 / std::max(std::sqrt(area), 1e-300);
  const double scale = std::max(*p95, floor);
  std::vector<double> a(nf);
  for (int f = 0; f < nf; ++f) {
    const double rel = d[f] / (std::abs(pc.kappa_max[f]) + std::abs(pc.kappa_min[f]) + floor);
    a[f] = std::min(1.0, d[f] / scale) * rel;
  }
  return a;
}

// Connected components of the face graph along couplings.
std::vector<int> components(int nf, const std::vector<Coupling>& cs, int& count) {
  UnionFind groups(nf);
  for (const Coupling& c : cs) groups.unite(c.f, c.g);
  std::vector<int> label(nf, -1), comp(nf);
  count = 0;
  for (int f = 0; f < nf; ++f) {
    const int r = groups.find(f);
    if (label[r] < 0) label[r] = count++;
    comp[f] = label[r];
  }
  return comp;
}

void add_block(std::vector<Eigen::Triplet<double>>& trips, int r, int c, Complex z) {
  trips.emplace_back(2 * r, 2 * c, z.real());
  trips.emplace_back(2 * r + 1, 2 * c + 1, z.real());
  if (r == c) return;  // Hermitian diagonal entries are real
  trips.emplace_back(2 * r + 1, 2 * c, z.imag());
  trips.emplace_back(2 * r, 2 * c + 1, -z.imag());
}

struct Constrained {
  std::vector<int> face_constraint;  // #F: index into options.constraints or -1
  std::vector<Vec3> direction;       // projected, normalized, per constraint
};

Constrained check_constraints(const Mesh& mesh, const FaceFrames& fr,
                              const std::vector<FieldConstraint>& cs) {
  Constrained out;
  out.face_constraint.assign(mesh.num_faces(), -1);
  for (std::size_t i = 0; i < cs.size(); ++i) {
    const int f = cs[i].face;
    if (f < 0 || f >= mesh.num_faces())
      throw InputError(
          fmt::format("field constraint {}: face {} out of range [0, {})", i, f, mesh.num_faces()));
    if (out.face_constraint[f] >= 0)
      throw InputError(fmt::format("field constraint {}: face {} is already constrained", i, f));
    const Vec3& d = cs[i].direction;
    if (!d.allFinite() || d.norm() == 0)
      throw InputError(fmt::format("field constraint {}: direction must be finite and nonzero", i));
    const Vec3 t = d - fr.normal[f].dot(d) * fr.normal[f];
    if (t.norm() <= 1e-9 * d.norm())
      throw InputError(fmt::format("field constraint {}: direction is normal to face {}", i, f));
    out.face_constraint[f] = static_cast<int>(i);
    out.direction.push_back(t.normalized());
  }
  return out;
}

// The quadratic problem over the free (unconstrained) faces.
struct System {
  std::vector<int> free_index;  // #F: row block of the face, or -1 if constrained
  int nfree = 0;
  SparseMatrix matrix;  // 2·nfree square, lower triangle
  Eigen::VectorXd rhs;  // 2·nfree
};

// E = Σ_e |u_g − r u_f|² + λ Σ_f a_f |u_f − c_f|² with r = e^{i4ρ}, minimized by the Hermitian
// system H u = b; assembled as its real 2×2-block form. Constrained faces u_fixed move to b.
System assemble(const std::vector<Coupling>& cs, const std::vector<int>& face_constraint,
                const std::vector<Complex>& u_fixed, const std::vector<double>& aniso,
                const std::vector<Complex>& target, double lambda) {
  const int nf = static_cast<int>(face_constraint.size());
  System sys;
  sys.free_index.assign(nf, -1);
  for (int f = 0; f < nf; ++f)
    if (face_constraint[f] < 0) sys.free_index[f] = sys.nfree++;
  std::vector<double> diag(sys.nfree, kShift);
  std::vector<Complex> rhs(sys.nfree, Complex(0.0));
  std::vector<Eigen::Triplet<double>> trips;
  trips.reserve(2 * static_cast<std::size_t>(sys.nfree) + 4 * cs.size());
  for (const Coupling& c : cs) {
    const Complex r = std::polar(1.0, 4.0 * c.rho);  // transports u_f into g
    const int i = sys.free_index[c.f], j = sys.free_index[c.g];
    if (i >= 0) diag[i] += 1.0;
    if (j >= 0) diag[j] += 1.0;
    if (i >= 0 && j >= 0) {
      if (j > i)
        add_block(trips, j, i, -r);  // H_gf
      else
        add_block(trips, i, j, -std::conj(r));  // H_fg
    } else if (j >= 0) {
      rhs[j] += r * u_fixed[c.f];
    } else if (i >= 0) {
      rhs[i] += std::conj(r) * u_fixed[c.g];
    }
  }
  for (int f = 0; f < nf; ++f) {
    const int i = sys.free_index[f];
    if (i < 0) continue;
    diag[i] += lambda * aniso[f];
    rhs[i] += lambda * aniso[f] * target[f];
  }
  for (int i = 0; i < sys.nfree; ++i) add_block(trips, i, i, Complex(diag[i]));
  sys.matrix.resize(2 * sys.nfree, 2 * sys.nfree);
  sys.matrix.setFromTriplets(trips.begin(), trips.end());
  sys.rhs.resize(2 * sys.nfree);
  for (int i = 0; i < sys.nfree; ++i) sys.rhs.segment<2>(2 * i) << rhs[i].real(), rhs[i].imag();
  return sys;
}

// Overwrites x on the faces of `loose` components with the smallest eigenvector of their
// (shifted) block, by inverse power iteration (as in Knöppel et al. 2013). The start, 1 in every
// face frame, moves with the mesh, so the result does too. The matrix is block diagonal over
// components, so one solve iterates all of them; each is normalized on its own.
void smoothest_fields(const SparseCholesky& solver, const System& sys, const std::vector<int>& comp,
                      const std::vector<char>& loose, Eigen::VectorXd& x) {
  const int nf = static_cast<int>(comp.size());
  const int ncomp = static_cast<int>(loose.size());
  Eigen::VectorXd y = Eigen::VectorXd::Zero(2 * sys.nfree);
  for (int f = 0; f < nf; ++f)
    if (sys.free_index[f] >= 0 && loose[comp[f]]) y[2 * sys.free_index[f]] = 1.0;
  auto normalize_per_component = [&](Eigen::VectorXd& v) {
    std::vector<double> norm2(ncomp, 0.0);
    for (int f = 0; f < nf; ++f)
      if (sys.free_index[f] >= 0)
        norm2[comp[f]] += v.segment<2>(2 * sys.free_index[f]).squaredNorm();
    for (int f = 0; f < nf; ++f)
      if (sys.free_index[f] >= 0 && norm2[comp[f]] > 0)
        v.segment<2>(2 * sys.free_index[f]) /= std::sqrt(norm2[comp[f]]);
  };
  normalize_per_component(y);
  for (int it = 0; it < kMaxPowerIterations; ++it) {
    Eigen::VectorXd next = solver.solve(y);
    normalize_per_component(next);
    const double change = (next - y).lpNorm<Eigen::Infinity>();
    y = std::move(next);
    if (change < 1e-10) break;
  }
  for (int f = 0; f < nf; ++f)
    if (sys.free_index[f] >= 0 && loose[comp[f]])
      x.segment<2>(2 * sys.free_index[f]) = y.segment<2>(2 * sys.free_index[f]);
}

}  // namespace

CrossField compute_cross_field(const Mesh& mesh, const Topology& topo,
                               const CrossFieldOptions& options) {
  if (!(options.alignment_weight >= 0) || !std::isfinite(options.alignment_weight))
    throw InputError("cross field: alignment_weight must be a finite number >= 0");
  const int nf = mesh.num_faces();
  CrossField out;
  if (nf == 0) return out;
  const PrincipalCurvatures pc = face_principal_curvatures(mesh, topo, options.curvature);
  const FaceFrames fr = face_frames(mesh, topo);
  const Constrained fixed = check_constraints(mesh, fr, options.constraints);
  std::vector<int> coupling_of_edge;
  const std::vector<Coupling> cs = couplings(mesh, topo, fr, coupling_of_edge);
  const std::vector<double> aniso = anisotropy(mesh, pc);
  const double lambda = options.alignment_weight;

  // Power vectors: the target c_f (max curvature direction, to the 4th power) and fixed values.
  std::vector<Complex> target(nf), u(nf, Complex(0.0));
  for (int f = 0; f < nf; ++f)
    target[f] = std::polar(1.0, 4.0 * angle_in_frame(fr, f, pc.max_direction[f]));
  for (int f = 0; f < nf; ++f)
    if (fixed.face_constraint[f] >= 0)
      u[f] =
          std::polar(1.0, 4.0 * angle_in_frame(fr, f, fixed.direction[fixed.face_constraint[f]]));

  const System sys = assemble(cs, fixed.face_constraint, u, aniso, target, lambda);
  if (sys.nfree > 0) {
    const SparseCholesky solver(sys.matrix);
    Eigen::VectorXd x = solver.solve(sys.rhs);
    // Components with no constraint and (next to) no anisotropy solve to ~0: give them their
    // smoothest field instead.
    int ncomp = 0;
    const std::vector<int> comp = components(nf, cs, ncomp);
    std::vector<double> anchor(ncomp, 0.0);
    for (int f = 0; f < nf; ++f)
      anchor[comp[f]] += fixed.face_constraint[f] >= 0 ? 1.0 : lambda * aniso[f];
    std::vector<char> loose(ncomp, 0);
    bool any_loose = false;
    for (int k = 0; k < ncomp; ++k) {
      loose[k] = anchor[k] < kMinAnchor;
      any_loose = any_loose || loose[k];
    }
    if (any_loose) smoothest_fields(solver, sys, comp, loose, x);
    for (int f = 0; f < nf; ++f)
      if (sys.free_index[f] >= 0)
        u[f] = Complex(x[2 * sys.free_index[f]], x[2 * sys.free_index[f] + 1]);
  }

  out.directions.resize(nf);
  for (int f = 0; f < nf; ++f) {
    if (fixed.face_constraint[f] >= 0) {
      out.directions[f] = fixed.direction[fixed.face_constraint[f]];
      continue;
    }
    // A power vector that vanished exactly (cancelling neighbours) falls back to curvature.
    const Complex z = std::abs(u[f]) > 0 ? u[f] : target[f];
    const double phi = 0.25 * std::arg(z);
    out.directions[f] = std::cos(phi) * fr.e1[f] + std::sin(phi) * fr.e2[f];
  }
  out.singularities = cross_field_singularities(mesh, topo, out.directions);
  return out;
}

CrossField compute_cross_field(const Mesh& mesh, const CrossFieldOptions& options) {
  return compute_cross_field(mesh, build_topology(mesh), options);
}

std::vector<Singularity> cross_field_singularities(const Mesh& mesh, const Topology& topo,
                                                   const std::vector<Vec3>& directions) {
  const int nf = mesh.num_faces();
  if (static_cast<int>(directions.size()) != nf)
    throw InputError(
        fmt::format("cross field has {} directions for a mesh of {} faces", directions.size(), nf));
  for (int f = 0; f < nf; ++f)
    if (!directions[f].allFinite())
      throw InputError(fmt::format("cross field direction of face {} is not finite", f));
  const FaceFrames fr = face_frames(mesh, topo);
  std::vector<int> coupling_of_edge;
  const std::vector<Coupling> cs = couplings(mesh, topo, fr, coupling_of_edge);
  std::vector<double> phi(nf);
  for (int f = 0; f < nf; ++f) phi[f] = angle_in_frame(fr, f, directions[f]);
  // Period jump per coupling, stored once for the direction f -> g so that crossing back is its
  // exact negative and the jumps cancel in the global sum.
  std::vector<int> jump(cs.size());
  for (std::size_t i = 0; i < cs.size(); ++i)
    jump[i] = static_cast<int>(std::lround((phi[cs[i].g] - phi[cs[i].f] - cs[i].rho) / kQuarter));

  // Corner angles from the same edge angles as rho, the third one closing the face to exactly π,
  // so that Σ_v defect = 2πχ holds (discrete Gauss–Bonnet) whatever the triangle quality.
  auto corner_angles = [&](int f) {
    std::array<double, 3> out_angle{};
    for (int k = 0; k < 2; ++k) {
      const int v = mesh.faces[f][k];
      // Direction v -> next and v -> previous vertex, from canonical edge angles.
      const int e_next = topo.face_edges[f][k], e_prev = topo.face_edges[f][(k + 2) % 3];
      const double to_next = fr.angle[f][k] + (topo.edges[e_next][0] == v ? 0.0 : std::numbers::pi);
      const double to_prev = fr.angle[f][(k + 2) % 3] + (topo.edges[e_prev][0] == v ? 0.0 : std::numbers::pi);
      double a = std::fmod(to_prev - to_next, 2.0 * std::numbers::pi);
      if (a < 0) a += 2.0 * std::numbers::pi;
      out_angle[k] = a;
    }
    out_angle[2] = std::numbers::pi - out_angle[0] - out_angle[1];
    return out_angle;
  };

  std::vector<Singularity> out;
  for (int v = 0; v < mesh.num_vertices(); ++v) {
    const int begin = topo.vertex_face_offsets[v], end = topo.vertex_face_offsets[v + 1];
    const int valence = end - begin;
    if (valence == 0) continue;
    const int f0 = topo.vertex_face_list[begin];
    int f = f0, steps = 0, jumps = 0;
    double holonomy = 0.0, angle_sum = 0.0;
    bool closed = false;
    while (steps <= valence) {
      const Tri& t = mesh.faces[f];
      const int k = t[0] == v ? 0 : (t[1] == v ? 1 : 2);
      if (std::count(t.begin(), t.end(), v) != 1) break;
      angle_sum += corner_angles(f)[k];
      ++steps;
      // Counter-clockwise about the outward normal: leave through the edge (v, previous vertex).
      const int e = topo.face_edges[f][(k + 2) % 3];
      const int ci = coupling_of_edge[e];
      if (ci < 0) break;  // boundary, non-manifold or inconsistently oriented
      const Coupling& c = cs[ci];
      const int sign = c.f == f ? 1 : -1;
      holonomy += sign * c.rho;
      jumps += sign * jump[ci];
      f = sign > 0 ? c.g : c.f;
      if (f == f0) {
        closed = true;
        break;
      }
    }
    if (!closed || steps != valence) continue;  // open or several fans: no index defined
    const double defect = 2.0 * std::numbers::pi - angle_sum;
    // holonomy ≡ defect (mod 2π); m counts the frame windings the atan2 branches introduced.
    const long m = std::lround((holonomy - defect) / (2.0 * std::numbers::pi));
    const int quarters = static_cast<int>(-4 * m - jumps);
    if (quarters != 0) out.push_back({v, quarters});
  }
  return out;
}

void write_field(const std::string& path, const std::vector<Vec3>& directions) {
  std::ofstream os(path);
  if (!os) throw InputError(path + ": cannot create the field file");
  os << directions.size() << '\n';
  for (const Vec3& d : directions) os << fmt::format("{} {} {}\n", d.x(), d.y(), d.z());
  os.flush();
  if (!os) throw InputError(path + ": writing the field file failed");
}

namespace {

// Splits on blanks; strips a trailing '\r' so files from Windows read the same.
std::vector<std::string_view> tokens(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && std::isspace(static_cast<unsigned char>(line[i]))) ++i;
    std::size_t j = i;
    while (j < line.size() && !std::isspace(static_cast<unsigned char>(line[j]))) ++j;
    if (j > i) out.push_back(line.substr(i, j - i));
    i = j;
  }
  return out;
}

template <class T>
bool parse(std::string_view s, T& value) {
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  return ec == std::errc() && ptr == s.data() + s.size();
}

}  // namespace

std::vector<Vec3> read_field(const std::string& path, int expected_face_count) {
  std::ifstream is(path);
  if (!is) throw InputError(path + ": cannot open the field file");
  auto fail = [&](long line, const std::string& what) {
    throw InputError(fmt::format("{}: line {}: {}", path, line, what));
  };
  std::string line;
  if (!std::getline(is, line)) fail(1, "empty file; expected the face count");
  const auto head = tokens(line);
  long count = -1;
  if (head.size() != 1 || !parse(head[0], count) || count < 0)
    fail(1, "expected the face count (one non-negative integer)");
  if (count != expected_face_count)
    fail(1, fmt::format("field has {} faces but the mesh has {}", count, expected_face_count));
  std::vector<Vec3> out;
  out.reserve(count);
  for (long i = 0; i < count; ++i) {
    const long n = i + 2;
    if (!std::getline(is, line))
      fail(n, fmt::format("end of file after {} of {} directions", i, count));
    const auto tok = tokens(line);
    Vec3 d;
    if (tok.size() != 3 || !parse(tok[0], d.x()) || !parse(tok[1], d.y()) || !parse(tok[2], d.z()))
      fail(n, "expected a direction 'x y z' (three numbers)");
    if (!d.allFinite()) fail(n, "direction is not finite");
    if (d.norm() == 0) fail(n, "direction is the zero vector");
    out.push_back(d.normalized());
  }
  for (long n = count + 2; std::getline(is, line); ++n)
    if (!tokens(line).empty())
      fail(n, fmt::format("unexpected content after the {} directions", count));
  return out;
}

std::vector<Vec3> read_field(const std::string& path, const Mesh& mesh) {
  std::vector<Vec3> field = read_field(path, mesh.num_faces());
  const std::vector<Vec3> normals = face_plane_normals(mesh, build_topology(mesh));
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const Vec3 t = field[f] - normals[f].dot(field[f]) * normals[f];
    if (t.norm() <= 1e-9)
      throw InputError(fmt::format("{}: line {}: direction is normal to face {}", path, f + 2, f));
    field[f] = t.normalized();
  }
  return field;
}

}  // namespace fabkit
