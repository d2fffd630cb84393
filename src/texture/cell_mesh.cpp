#include "texture/cell_mesh.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <numbers>
#include <numeric>
#include <unordered_map>

#include "core/error.h"
#include "core/point_index.h"
#include "texture/cell_checks.h"
#include "texture/face_key.h"
#include "texture/symmetry.h"

namespace fabkit::texture {
namespace {

double signed_volume(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  return (b - a).cross(c - a).dot(d - a) / 6.0;
}

// Root of f(t) = field(a + t (b − a)) on [0, 1] with f(0), f(1) of opposite signs: Illinois
// false position (superlinear, keeps the bracket).
template <typename Field>
double find_crossing(const Field& field, const Vec3& a, const Vec3& b, double fa, double fb, double ftol) {
  double t0 = 0.0, t1 = 1.0;
  int side = 0;
  for (int it = 0; it < 60; ++it) {
    const double t = (t0 * fb - t1 * fa) / (fb - fa);
    const double ft = field(a + t * (b - a));
    if (std::abs(ft) <= ftol || t1 - t0 < 1e-12) return t;
    if ((ft < 0) == (fa < 0)) {
      t0 = t;
      fa = ft;
      if (side == -1) fb *= 0.5;
      side = -1;
    } else {
      t1 = t;
      fb = ft;
      if (side == 1) fa *= 0.5;
      side = 1;
    }
  }
  return (t0 * fb - t1 * fa) / (fb - fa);
}

std::uint64_t pair_key(int a, int b) {
  if (a > b) std::swap(a, b);
  return (static_cast<std::uint64_t>(a) << 32) | static_cast<std::uint32_t>(b);
}

void check_symmetric(const WireNetwork& wire, double tol) {
  PointIndex index(tol);
  for (const Vec3& p : wire.positions) index.insert(p);
  std::unordered_map<std::uint64_t, int> edges;
  for (const auto& e : wire.edges) edges.emplace(pair_key(index.find(wire.positions[e[0]]), index.find(wire.positions[e[1]])), 0);
  for (const CubeSymmetry& g : cube_symmetries())
    for (const auto& e : wire.edges) {
      const int a = index.find(apply_symmetry(g, wire.positions[e[0]]));
      const int b = index.find(apply_symmetry(g, wire.positions[e[1]]));
      if (a < 0 || b < 0 || !edges.count(pair_key(a, b)))
        throw InputError("wire network is not symmetric under the cube's 48 symmetries (O_h), which the cell mesher needs");
    }
}

// Signs: −1 inside, 0 on the surface, +1 outside.
int sign_of(double v) { return v < 0 ? -1 : (v > 0 ? 1 : 0); }

void add_tet(std::vector<std::array<int, 4>>& out, const std::vector<Vec3>& pos, std::array<int, 4> t, double min_volume,
             int& dropped) {
  const double v = signed_volume(pos[t[0]], pos[t[1]], pos[t[2]], pos[t[3]]);
  if (std::abs(v) <= min_volume) {
    ++dropped;
    return;
  }
  if (v < 0) std::swap(t[2], t[3]);
  out.push_back(t);
}

// A prism with bottom (v0, v1, v2) and top (v3, v4, v5), v_{i+3} over v_i, into three tets so
// that every quad face is split by the diagonal through its smallest id (Dompierre et al. 1999),
// which neighbours sharing the quad agree on.
void split_prism(std::array<int, 6> v, std::vector<std::array<int, 4>>& out, const std::vector<Vec3>& pos,
                 double min_volume, int& dropped) {
  const int m = static_cast<int>(std::min_element(v.begin(), v.end()) - v.begin());
  if (m >= 3) std::swap_ranges(v.begin(), v.begin() + 3, v.begin() + 3);
  const int r = m % 3;
  std::array<int, 6> w;
  for (int i = 0; i < 3; ++i) {
    w[i] = v[(i + r) % 3];
    w[i + 3] = v[3 + (i + r) % 3];
  }
  add_tet(out, pos, {w[0], w[4], w[5], w[3]}, min_volume, dropped);
  if (std::min(w[1], w[5]) < std::min(w[2], w[4])) {
    add_tet(out, pos, {w[0], w[1], w[2], w[5]}, min_volume, dropped);
    add_tet(out, pos, {w[0], w[1], w[5], w[4]}, min_volume, dropped);
  } else {
    add_tet(out, pos, {w[0], w[1], w[2], w[4]}, min_volume, dropped);
    add_tet(out, pos, {w[0], w[4], w[2], w[5]}, min_volume, dropped);
  }
}

// Pyramid with apex c over the quad (q0, q1, q2, q3), cut along the diagonal through its
// smallest id.
void split_pyramid(int c, const std::array<int, 4>& q, std::vector<std::array<int, 4>>& out,
                   const std::vector<Vec3>& pos, double min_volume, int& dropped) {
  if (std::min(q[0], q[2]) < std::min(q[1], q[3])) {
    add_tet(out, pos, {c, q[0], q[1], q[2]}, min_volume, dropped);
    add_tet(out, pos, {c, q[0], q[2], q[3]}, min_volume, dropped);
  } else {
    add_tet(out, pos, {c, q[0], q[1], q[3]}, min_volume, dropped);
    add_tet(out, pos, {c, q[1], q[2], q[3]}, min_volume, dropped);
  }
}

double tet_dihedral_extremes(const Vec3* p, double& lo, double& hi) {
  // Faces opposite each vertex; the dihedral angle at edge (i, j) is π minus the angle between
  // the outward normals of the two faces containing it.
  Vec3 n[4];
  const int f[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};
  for (int i = 0; i < 4; ++i) n[i] = (p[f[i][1]] - p[f[i][0]]).cross(p[f[i][2]] - p[f[i][0]]).normalized();
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j) {
      const double c = std::clamp(-n[i].dot(n[j]), -1.0, 1.0);
      const double a = std::acos(c) * 180.0 / std::numbers::pi;
      lo = std::min(lo, a);
      hi = std::max(hi, a);
    }
  return lo;
}

}  // namespace

class BaseMesher {
 public:
  BaseMesher(int n, const StrutField& field, const CellMeshOptions& options)
      : n_(n), d_(n), side_(n + 1), h_(2.0 / n), field_(field), options_(options) {
    // Lattice vertices of T: doubled coordinates D ≥ I ≥ J ≥ K ≥ 0 over [0, 1] (cube corners:
    // all even; face centres: two odd; cube centres: all odd), and the 24-tet split of each cube
    // (centre, face centre, face edge) kept where the tet lies in T.
    vertex_of_.assign(static_cast<size_t>(side_) * side_ * side_, -1);
    const auto vertex = [&](const std::array<int, 3>& q) {
      int& v = vertex_of_[(static_cast<size_t>(q[0]) * side_ + q[1]) * side_ + q[2]];
      if (v < 0) {
        v = static_cast<int>(lattice_.size());
        lattice_.push_back(q);
      }
      return v;
    };
    const int m = n / 2;
    for (int i = 0; i < m; ++i)
      for (int j = 0; j <= i; ++j)
        for (int k = 0; k <= j; ++k) {
          const std::array<int, 3> c{2 * i + 1, 2 * j + 1, 2 * k + 1};
          const std::array<int, 3> idx{i, j, k};
          for (int a = 0; a < 3; ++a)
            for (int s = 0; s < 2; ++s) {
              std::array<int, 3> f = c;
              f[a] = 2 * (idx[a] + s);
              const int b = (a + 1) % 3, cc = (a + 2) % 3;
              const int lo_b = 2 * idx[b], lo_c = 2 * idx[cc];
              const int corner[4][2] = {{lo_b, lo_c}, {lo_b + 2, lo_c}, {lo_b + 2, lo_c + 2}, {lo_b, lo_c + 2}};
              for (int e = 0; e < 4; ++e) {
                std::array<int, 3> p0 = f, p1 = f;
                p0[b] = corner[e][0];
                p0[cc] = corner[e][1];
                p1[b] = corner[(e + 1) % 4][0];
                p1[cc] = corner[(e + 1) % 4][1];
                std::array<int, 3> sum;
                for (int q = 0; q < 3; ++q) sum[q] = c[q] + f[q] + p0[q] + p1[q];
                if (!(sum[0] > sum[1] && sum[1] > sum[2] && sum[2] > 0 && sum[0] < 4 * d_)) continue;
                background_.push_back({vertex(c), vertex(f), vertex(p0), vertex(p1)});
              }
            }
        }
    nv_ = static_cast<int>(lattice_.size());
    lattice_pos_.resize(nv_);
    planes_.resize(nv_);
    for (int v = 0; v < nv_; ++v) {
      const auto& l = lattice_[v];
      lattice_pos_[v] = Vec3(l[0], l[1], l[2]) / static_cast<double>(d_);
      planes_[v] =
          static_cast<unsigned char>((l[0] == l[1]) | (l[1] == l[2]) << 1 | (l[2] == 0) << 2 | (l[0] == d_) << 3);
    }
    background_volume_.resize(background_.size());
    for (size_t t = 0; t < background_.size(); ++t) {
      auto& b = background_[t];
      double v = signed_volume(lattice_pos_[b[0]], lattice_pos_[b[1]], lattice_pos_[b[2]], lattice_pos_[b[3]]);
      if (v < 0) {
        std::swap(b[2], b[3]);
        v = -v;
      }
      background_volume_[t] = v;
    }
    vertex_tets_.resize(nv_);
    vertex_edges_.resize(nv_);
    for (size_t t = 0; t < background_.size(); ++t) {
      const auto& b = background_[t];
      for (int q = 0; q < 4; ++q) vertex_tets_[b[q]].push_back(static_cast<int>(t));
      for (int q = 0; q < 4; ++q)
        for (int r = q + 1; r < 4; ++r) {
          const auto [it, fresh] = edge_id_.emplace(pair_key(b[q], b[r]), static_cast<int>(edges_.size()));
          if (fresh) {
            edges_.push_back({std::min(b[q], b[r]), std::max(b[q], b[r])});
            vertex_edges_[b[q]].push_back(it->second);
            vertex_edges_[b[r]].push_back(it->second);
          }
        }
    }
    no_snap_.assign(nv_, 0);
  }

  int vertices() const { return nv_; }
  int background_tets() const { return static_cast<int>(background_.size()); }
  double phi(int v) const { return phi_[v]; }
  double phi_at(int I, int J, int K) const {
    const int v = vertex_of_[(static_cast<size_t>(I) * side_ + J) * side_ + K];
    return v >= 0 ? phi_[v] : field_(Vec3(I, J, K) / static_cast<double>(d_)) - offset_;
  }
  const std::vector<Vec3>& positions() const { return pos_; }
  int snapped() const { return snapped_; }
  int dropped() const { return dropped_; }

  //! Values of the shifted field at the lattice, then the snap step.
  void evaluate(double offset) {
    offset_ = offset;
    phi_.resize(nv_);
    for (int v = 0; v < nv_; ++v) {
      phi_[v] = field_(lattice_pos_[v]) - offset;
      // A lattice vertex exactly on the surface counts as outside (simulation of simplicity):
      // only snapped vertices are on the surface, and they can be undone.
      if (phi_[v] == 0) phi_[v] = std::numeric_limits<double>::min();
    }
    crossing_.assign(edges_.size(), std::nan(""));
    snap();
  }

  //! Undoes the snap of lattice vertex v for good (if it was snapped). Returns whether it was.
  bool unsnap(int v) {
    if (v >= nv_ || value_[v] != 0 || no_snap_[v]) return false;
    no_snap_[v] = 1;
    value_[v] = phi_[v];
    pos_[v] = lattice_pos_[v];
    --snapped_;
    return true;
  }

  //! The cut step: the material tets of T (ids into positions(), which gains the cut points).
  std::vector<std::array<int, 4>> cut() {
    pos_.resize(nv_);
    cut_vertex_.clear();
    dropped_ = 0;
    const double min_volume = 1e-14 * h_ * h_ * h_;
    std::vector<std::array<int, 4>> tets;
    for (const auto& b : background_) {
      int minus[4], zero[4], plus[4], nm = 0, nz = 0, np = 0;
      for (int q = 0; q < 4; ++q) {
        const int s = sign_of(value_[b[q]]);
        (s < 0 ? minus[nm++] : s > 0 ? plus[np++] : zero[nz++]) = b[q];
      }
      if (nm == 0) continue;
      if (np == 0) {
        add_tet(tets, pos_, b, min_volume, dropped_);
        continue;
      }
      if (nm == 1) {
        std::array<int, 4> t{minus[0], 0, 0, 0};
        int k = 1;
        for (int q = 0; q < nz; ++q) t[k++] = zero[q];
        for (int q = 0; q < np; ++q) t[k++] = cut_point(minus[0], plus[q]);
        add_tet(tets, pos_, t, min_volume, dropped_);
      } else if (nm == 2 && nz == 1) {
        const int a = minus[0], bb = minus[1], c = zero[0], d = plus[0];
        split_pyramid(c, {a, bb, cut_point(bb, d), cut_point(a, d)}, tets, pos_, min_volume, dropped_);
      } else if (nm == 2) {
        const int a = minus[0], bb = minus[1], c = plus[0], d = plus[1];
        split_prism({a, cut_point(a, c), cut_point(a, d), bb, cut_point(bb, c), cut_point(bb, d)}, tets, pos_,
                    min_volume, dropped_);
      } else {
        const int d = plus[0];
        split_prism({minus[0], minus[1], minus[2], cut_point(minus[0], d), cut_point(minus[1], d), cut_point(minus[2], d)},
                    tets, pos_, min_volume, dropped_);
      }
    }
    return tets;
  }

  double volume(const std::vector<std::array<int, 4>>& tets) const {
    double v = 0.0;
    for (const auto& t : tets) v += signed_volume(pos_[t[0]], pos_[t[1]], pos_[t[2]], pos_[t[3]]);
    return v;
  }

 private:
  // Crossing parameter of an edge from its smaller id (both ends on the lattice).
  double edge_t(int e) {
    if (std::isnan(crossing_[e])) {
      const auto [a, b] = edges_[e];
      const StrutField& f = field_;
      const double off = offset_;
      const auto shifted = [&f, off](const Vec3& p) { return f(p) - off; };
      crossing_[e] = find_crossing(shifted, lattice_pos_[a], lattice_pos_[b], phi_[a], phi_[b], 1e-10 * h_);
    }
    return crossing_[e];
  }

  int cut_point(int a, int b) {
    const int e = edge_id_.at(pair_key(a, b));
    const auto [it, fresh] = cut_vertex_.emplace(e, static_cast<int>(pos_.size()));
    if (fresh) {
      const auto [lo, hi] = edges_[e];
      pos_.push_back(pos_[lo] + edge_t(e) * (pos_[hi] - pos_[lo]));
    }
    return it->second;
  }

  // A vertex close to the surface along an admissible edge (one inside every mirror plane the
  // vertex lies on) moves onto it, unless that would flatten a tet (isosurface stuffing).
  void snap() {
    value_ = phi_;
    pos_ = lattice_pos_;
    snapped_ = 0;
    for (int v = 0; v < nv_; ++v) {
      if (no_snap_[v]) continue;
      int best_edge = -1;
      double best = options_.snap_fraction;
      for (int e : vertex_edges_[v]) {
        const int w = edges_[e][0] == v ? edges_[e][1] : edges_[e][0];
        if (sign_of(value_[w]) * sign_of(value_[v]) >= 0) continue;
        if ((planes_[v] & ~planes_[w]) != 0) continue;
        const double t = edge_t(e);
        const double from_v = edges_[e][0] == v ? t : 1.0 - t;
        if (from_v < best) {
          best = from_v;
          best_edge = e;
        }
      }
      if (best_edge < 0) continue;
      const auto [a, b] = edges_[best_edge];
      pos_[v] = lattice_pos_[a] + crossing_[best_edge] * (lattice_pos_[b] - lattice_pos_[a]);
      bool ok = true;
      for (int t : vertex_tets_[v]) {
        const auto& bt = background_[t];
        if (signed_volume(pos_[bt[0]], pos_[bt[1]], pos_[bt[2]], pos_[bt[3]]) <
            options_.min_volume_ratio * background_volume_[t]) {
          ok = false;
          break;
        }
      }
      if (!ok) {
        pos_[v] = lattice_pos_[v];
        continue;
      }
      value_[v] = 0.0;
      ++snapped_;
    }
  }

  int n_, d_, side_;
  double h_;
  const StrutField& field_;
  const CellMeshOptions& options_;
  std::vector<int> vertex_of_;
  std::vector<std::array<int, 3>> lattice_;
  std::vector<std::array<int, 4>> background_;
  std::vector<double> background_volume_;
  int nv_ = 0;
  std::vector<Vec3> lattice_pos_;
  std::vector<unsigned char> planes_;
  std::unordered_map<std::uint64_t, int> edge_id_;
  std::vector<std::array<int, 2>> edges_;
  std::vector<std::vector<int>> vertex_tets_, vertex_edges_;
  std::vector<char> no_snap_;
  double offset_ = 0.0;
  std::vector<double> phi_, value_, crossing_;
  std::vector<Vec3> pos_;
  std::unordered_map<int, int> cut_vertex_;
  int snapped_ = 0, dropped_ = 0;
};

int automatic_resolution(const WireNetwork& wire, const CellMeshOptions& options) {
  double r_min = 1e30;
  for (const Strut& s : wire_struts(wire)) r_min = std::min({r_min, s.ra, s.rb});
  if (wire.edges.empty() || !(r_min > 0)) throw InputError("wire network has a bar of zero thickness");
  const int n = static_cast<int>(std::ceil(2.0 * options.cells_per_radius / r_min));
  return std::max(8, n + (n % 2));
}

CellMesh mesh_cell(const WireNetwork& wire, const CellMeshOptions& options) {
  if (wire.edges.empty()) throw InputError("wire network has no edges");
  check_symmetric(wire, 1e-7);
  const std::vector<Strut> all_struts = wire_struts(wire);
  CellMesh cell;
  cell.cell_size_mm = options.cell_size_mm > 0 ? options.cell_size_mm : wire.cell_size_mm;
  const int n = options.resolution > 0 ? options.resolution : automatic_resolution(wire, options);
  if (n % 2 != 0 || n < 2) throw InputError("cell mesh resolution must be an even number >= 2");
  if (n > 400) throw InputError("cell mesh resolution " + std::to_string(n) + " is above the supported 400");
  cell.resolution = n;
  const int D = n;  // doubled lattice over [0, 1]: cube corners even, face/cube centres odd
  const double h = 2.0 / n;
  const auto report = [&](double f) {
    if (options.progress) options.progress(f);
  };

  // Bars near the octant [0, 1]³ that contains the base tetrahedron T.
  std::vector<Strut> near;
  for (const Strut& s : all_struts) {
    const double grow = std::max(s.ra, s.rb) + h;
    const Vec3 lo = s.a.cwiseMin(s.b).array() - grow, hi = s.a.cwiseMax(s.b).array() + grow;
    if ((lo.array() < 1.0).all() && (hi.array() > 0.0).all()) near.push_back(s);
  }
  const StrutField field(near, Vec3::Constant(-h), Vec3::Constant(1.0 + h), std::clamp(n / 4, 1, 32), h);

  BaseMesher mesher(n, field, options);
  cell.background_tets = mesher.background_tets();
  report(0.1);

  // Volume correction: the stuffed surface is inscribed in the curved one, so the mesh misses
  // volume of order h². Estimate the true volume by Richardson extrapolation from this grid and
  // one twice as fine (V ≈ (4 V_{h/2} − V_h)/3), then offset the surface so that the mesh has it.
  double offset = 0.0;
  if (options.volume_correction) {
    mesher.evaluate(0.0);
    const double v0 = mesher.volume(mesher.cut());
    BaseMesher fine(2 * n, field, options);
    fine.evaluate(0.0);
    const double v_fine = fine.volume(fine.cut());
    const double target = (4.0 * v_fine - v0) / 3.0;
    cell.volume_estimate_fraction = target * 48.0 / 8.0;
    // Secant iterations on the offset; the volume jumps a little where snaps switch, so the
    // best offset seen is kept.
    double x0 = 0.0, f0 = v0 - target, x1 = 0.02 * h;
    double best = 0.0, best_error = std::abs(f0);
    for (int it = 0; it < 8 && best_error > 1e-5 * target; ++it) {
      mesher.evaluate(x1);
      const double f1 = mesher.volume(mesher.cut()) - target;
      if (std::abs(f1) < best_error) {
        best = x1;
        best_error = std::abs(f1);
      }
      if (f1 == f0) break;
      const double x2 = x1 - f1 * (x1 - x0) / (f1 - f0);
      x0 = x1;
      f0 = f1;
      x1 = std::clamp(x2, -0.5 * h, 0.5 * h);
    }
    offset = best;
  }
  cell.offset_mm = offset * 0.5 * cell.cell_size_mm;
  mesher.evaluate(offset);
  report(0.45);

  // Enclosed voids (§5.3 printability criterion 1): on a grid over the full cell, from the bars'
  // distance in T by symmetry (the geometry's, without the volume correction's offset, which is a
  // discretization correction of a fraction of the mesh spacing). Its spacing is at most half the
  // mesh's and at most min_void_mm / 2 (up to 100 intervals across half the cell), so that
  // whether a piece of empty space is enclosed, and how wide it is, do not depend on the mesh
  // resolution. Distances are in cell units (the cell is 2 wide, a unit is cell_size / 2 mm): a
  // void min_void_mm across holds a ball of radius min_void_mm / cell_size units. The field is
  // capped at h, so a piece reaching the cap is a void whatever its width.
  {
    const int Dv = options.min_void_mm > 0
                       ? std::max(D, std::min(100, static_cast<int>(std::ceil(cell.cell_size_mm / options.min_void_mm))))
                       : D;
    const int side = Dv + 1;
    std::vector<double> half_grid(static_cast<size_t>(side) * side * side, 0.0);
    for (int I = 0; I <= Dv; ++I)
      for (int J = 0; J <= I; ++J)
        for (int K = 0; K <= J; ++K)
          half_grid[(static_cast<size_t>(I) * side + J) * side + K] = field(Vec3(I, J, K) / static_cast<double>(Dv));
    const int g = 2 * Dv;
    std::vector<double> grid(static_cast<size_t>(g) * g * g);
    for (int i = 0; i < g; ++i)
      for (int j = 0; j < g; ++j)
        for (int k = 0; k < g; ++k) {
          int c0 = std::abs(i - Dv), c1 = std::abs(j - Dv), c2 = std::abs(k - Dv);  // sorted, largest first
          if (c0 < c1) std::swap(c0, c1);
          if (c1 < c2) std::swap(c1, c2);
          if (c0 < c1) std::swap(c0, c1);
          grid[(static_cast<size_t>(i) * g + j) * g + k] = half_grid[(static_cast<size_t>(c0) * side + c1) * side + c2];
        }
    const VoidCount voids = count_enclosed_voids(grid, g, std::min(options.min_void_mm / cell.cell_size_mm, h));
    cell.enclosed_voids = voids.voids;
    cell.enclosed_pockets = voids.pockets;
  }

  // Cut, mirror, check; where the surface pinches (a non-manifold edge or vertex, which
  // under-resolved features can cause after snapping), undo the snaps there and cut again.
  const double half = 0.5 * cell.cell_size_mm;
  const int nv = mesher.vertices();
  for (int round = 0;; ++round) {
    const std::vector<std::array<int, 4>> tets = mesher.cut();
    const std::vector<Vec3>& pos = mesher.positions();
    cell.dropped_tets = mesher.dropped();
    if (tets.empty()) throw InputError("the bars leave the cell empty at this resolution");

    // The 48 mirror images, merged by exact coordinates; origin = the T vertex of each node.
    PointIndex node_of(0.0);  // exact coordinates (−0 = +0)
    std::vector<Vec3> nodes;
    std::vector<int> origin;
    std::vector<int> map(pos.size());
    cell.tets.tets.clear();
    cell.tets.tets.reserve(tets.size() * 48);
    for (const CubeSymmetry& g : cube_symmetries()) {
      std::fill(map.begin(), map.end(), -1);
      const bool flip = g.cast<double>().determinant() < 0;
      for (const auto& t : tets) {
        std::array<int, 4> out;
        for (int q = 0; q < 4; ++q) {
          int& id = map[t[q]];
          if (id < 0) {
            const Vec3 p = apply_symmetry(g, pos[t[q]]);
            id = node_of.insert(p);
            if (id == static_cast<int>(nodes.size())) {
              nodes.push_back(p);
              origin.push_back(t[q]);
            }
          }
          out[q] = id;
        }
        if (flip) std::swap(out[2], out[3]);
        cell.tets.tets.push_back(out);
      }
    }
    cell.tets.nodes.resize(nodes.size());
    for (size_t i = 0; i < nodes.size(); ++i) cell.tets.nodes[i] = (nodes[i].array() + 1.0) * half;

    // Boundary surface: the faces of one tet only.
    cell.surface = Mesh{};
    std::unordered_map<FaceKey, std::pair<int, Tri>, FaceKeyHash> faces;  // sorted ids → (count, outward face)
    faces.reserve(cell.tets.tets.size() * 3);
    for (const auto& t : cell.tets.tets) {
      constexpr int f[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};
      for (const auto& fi : f) {
        const Tri tri{t[fi[0]], t[fi[1]], t[fi[2]]};
        ++faces.emplace(FaceKey::of(tri), std::make_pair(0, tri)).first->second.first;
      }
    }
    std::vector<int> used(cell.tets.nodes.size(), -1), surface_node;
    for (const auto& [key, entry] : faces) {
      if (entry.first != 1) continue;
      Tri tri = entry.second;
      for (int& v : tri) {
        if (used[v] < 0) {
          used[v] = static_cast<int>(cell.surface.positions.size());
          cell.surface.positions.push_back(cell.tets.nodes[v]);
          surface_node.push_back(v);
        }
        v = used[v];
      }
      cell.surface.faces.push_back(tri);
    }
    std::vector<int> bad;
    surface_defects(cell.surface, nullptr, &bad);
    int undone = 0;
    for (int sv : bad) {
      const int v = origin[surface_node[sv]];
      if (v < nv && mesher.unsnap(v)) {
        ++cell.unsnapped_vertices;
        ++undone;
      }
    }
    if (undone == 0 || round >= 20) break;
  }
  cell.snapped_vertices = mesher.snapped();
  report(0.8);

  // Volume and quality.
  cell.min_dihedral_deg = 180.0;
  cell.max_dihedral_deg = 0.0;
  double volume = 0.0;
  for (const auto& t : cell.tets.tets) {
    const Vec3 p[4] = {cell.tets.nodes[t[0]], cell.tets.nodes[t[1]], cell.tets.nodes[t[2]], cell.tets.nodes[t[3]]};
    volume += signed_volume(p[0], p[1], p[2], p[3]);
    tet_dihedral_extremes(p, cell.min_dihedral_deg, cell.max_dihedral_deg);
  }
  cell.volume_mm3 = volume;
  cell.volume_fraction = volume / std::pow(cell.cell_size_mm, 3);
  report(1.0);
  return cell;
}

}  // namespace fabkit::texture
