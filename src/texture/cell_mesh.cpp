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
#include "texture/symmetry.h"

namespace fabkit::texture {

namespace {


double signed_volume(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  return (b - a).cross(c - a).dot(d - a) / 6.0;
}

// Radius of every node (kNodes) or edge (kEdges) end, in cell units.
std::array<double, 2> edge_radii(const WireNetwork& wire, int e, double to_units) {
  if (wire.thickness_on == ThicknessOn::kNodes)
    return {0.5 * wire.thickness_mm[wire.edges[e][0]] * to_units, 0.5 * wire.thickness_mm[wire.edges[e][1]] * to_units};
  const double r = 0.5 * wire.thickness_mm[e] * to_units;
  return {r, r};
}

// Bars binned on a grid over a box: a point's distance is the minimum over its bin's bars,
// capped at `cap`. A bar is in every bin its bounding box, grown by its radius and the cap,
// touches, so within `cap` of the surface the value is the exact distance (continuous).
class StrutField {
 public:
  StrutField(std::vector<Strut> struts, const Vec3& lo, const Vec3& hi, int bins, double cap)
      : struts_(std::move(struts)), lo_(lo), bins_(bins), cap_(cap) {
    cell_ = (hi - lo) / bins;
    lists_.resize(static_cast<size_t>(bins) * bins * bins);
    for (int s = 0; s < static_cast<int>(struts_.size()); ++s) {
      const Strut& st = struts_[s];
      const double grow = std::max(st.ra, st.rb) + cap;
      const Vec3 smin = st.a.cwiseMin(st.b).array() - grow;
      const Vec3 smax = st.a.cwiseMax(st.b).array() + grow;
      int b0[3], b1[3];
      bool empty = false;
      for (int k = 0; k < 3; ++k) {
        b0[k] = std::max(0, static_cast<int>(std::floor((smin[k] - lo_[k]) / cell_[k])));
        b1[k] = std::min(bins - 1, static_cast<int>(std::floor((smax[k] - lo_[k]) / cell_[k])));
        if (b0[k] > b1[k]) empty = true;
      }
      if (empty) continue;
      for (int i = b0[0]; i <= b1[0]; ++i)
        for (int j = b0[1]; j <= b1[1]; ++j)
          for (int k = b0[2]; k <= b1[2]; ++k) lists_[(static_cast<size_t>(i) * bins + j) * bins + k].push_back(s);
    }
  }

  double operator()(const Vec3& p) const {
    int b[3];
    for (int k = 0; k < 3; ++k)
      b[k] = std::clamp(static_cast<int>(std::floor((p[k] - lo_[k]) / cell_[k])), 0, bins_ - 1);
    double d = cap_;
    for (int s : lists_[(static_cast<size_t>(b[0]) * bins_ + b[1]) * bins_ + b[2]])
      d = std::min(d, round_cone_distance(p, struts_[s]));
    return d;
  }

 private:
  std::vector<Strut> struts_;
  Vec3 lo_, cell_;
  int bins_;
  double cap_;
  std::vector<std::vector<int>> lists_;
};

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

// Exact coordinates as a hash key (−0 folded onto +0).
struct ExactKey {
  std::array<std::uint64_t, 3> bits;
  bool operator==(const ExactKey& o) const { return bits == o.bits; }
};
struct ExactKeyHash {
  size_t operator()(const ExactKey& k) const {
    std::uint64_t h = 1469598103934665603ull;
    for (std::uint64_t b : k.bits) h = (h ^ b) * 1099511628211ull ^ (b >> 29);
    return static_cast<size_t>(h);
  }
};
ExactKey exact_key(const Vec3& p) {
  ExactKey k{};
  for (int a = 0; a < 3; ++a) {
    const double v = p[a] + 0.0;
    std::memcpy(&k.bits[a], &v, sizeof v);
  }
  return k;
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

// Bounded connected pieces of {phi >= 0} on the periodic n³ corner grid (6-neighbours).
int count_enclosed_voids(const std::vector<double>& phi, int n) {
  const auto at = [n](int i, int j, int k) { return (static_cast<size_t>(i) * n + j) * n + k; };
  std::vector<std::array<int, 3>> lift(phi.size());
  std::vector<char> seen(phi.size(), 0);
  int enclosed = 0;
  std::vector<size_t> queue;
  for (size_t s = 0; s < phi.size(); ++s) {
    if (seen[s] || phi[s] < 0) continue;
    bool percolates = false;
    queue.assign(1, s);
    seen[s] = 1;
    lift[s] = {static_cast<int>(s / (static_cast<size_t>(n) * n)), static_cast<int>((s / n) % n), static_cast<int>(s % n)};
    for (size_t q = 0; q < queue.size(); ++q) {
      const std::array<int, 3> l = lift[queue[q]];
      for (int a = 0; a < 3; ++a)
        for (int d = -1; d <= 1; d += 2) {
          std::array<int, 3> m = l;
          m[a] += d;
          const int i = ((m[0] % n) + n) % n, j = ((m[1] % n) + n) % n, k = ((m[2] % n) + n) % n;
          const size_t id = at(i, j, k);
          if (phi[id] < 0) continue;
          if (seen[id]) {
            if (lift[id] != m) percolates = true;
            continue;
          }
          seen[id] = 1;
          lift[id] = m;
          queue.push_back(id);
        }
    }
    if (!percolates) ++enclosed;
  }
  return enclosed;
}

// Edges not shared by exactly one face in each direction, and vertices whose faces do not form a
// single fan. Fills `check` and/or lists the vertices of every defect in `bad`.
void surface_defects(const Mesh& surface, SurfaceCheck* check, std::vector<int>* bad) {
  SurfaceCheck c;
  std::unordered_map<std::uint64_t, int> directed;  // (u, v) → count
  directed.reserve(surface.faces.size() * 3);
  for (const Tri& f : surface.faces)
    for (int k = 0; k < 3; ++k)
      ++directed[(static_cast<std::uint64_t>(f[k]) << 32) | static_cast<std::uint32_t>(f[(k + 1) % 3])];
  std::vector<char> flagged(surface.positions.size(), 0);
  for (const auto& [key, count] : directed) {
    const std::uint64_t u = key >> 32, v = key & 0xffffffffu;
    const auto it = directed.find((v << 32) | u);
    const int back = it == directed.end() ? 0 : it->second;
    if (back != 0 && count == 1 && back == 1) continue;
    if (back == 0) ++c.boundary_edges;
    else ++c.non_manifold_edges;
    flagged[u] = flagged[v] = 1;
  }
  // One fan per vertex: the link edges (next → previous corner) must form a single cycle.
  std::vector<std::vector<std::pair<int, int>>> link(surface.positions.size());
  for (const Tri& f : surface.faces)
    for (int k = 0; k < 3; ++k) link[f[k]].push_back({f[(k + 1) % 3], f[(k + 2) % 3]});
  for (size_t vi = 0; vi < link.size(); ++vi) {
    const auto& l = link[vi];
    if (l.empty()) continue;
    std::unordered_map<int, int> next;
    bool non_manifold = false;
    for (const auto& [a, b] : l)
      if (!next.emplace(a, b).second) non_manifold = true;
    if (!non_manifold) {
      int steps = 0, x = l[0].first;
      do {
        const auto it = next.find(x);
        if (it == next.end()) {
          non_manifold = true;
          break;
        }
        x = it->second;
        ++steps;
      } while (x != l[0].first && steps <= static_cast<int>(l.size()));
      if (steps != static_cast<int>(l.size())) non_manifold = true;
    }
    if (non_manifold) {
      ++c.non_manifold_vertices;
      flagged[vi] = 1;
    }
  }
  c.closed = c.boundary_edges == 0 && c.non_manifold_edges == 0;
  c.manifold = c.non_manifold_edges == 0 && c.non_manifold_vertices == 0;
  for (const Tri& f : surface.faces)
    c.volume += surface.positions[f[0]].dot(surface.positions[f[1]].cross(surface.positions[f[2]])) / 6.0;
  if (check) *check = c;
  if (bad)
    for (size_t v = 0; v < flagged.size(); ++v)
      if (flagged[v]) bad->push_back(static_cast<int>(v));
}

}  // namespace

double round_cone_distance(const Vec3& p, const Strut& s) {
  // In the half-plane (u along the axis from a, v ≥ 0 the distance from it), the hull of the two
  // circles is bounded by the common tangent with unit normal n = (sin α, cos α),
  // sin α = (ra − rb)/L. Along the tangent direction (cos α, −sin α) the tangent points sit at
  // 0 (on circle a) and L cos α (on circle b); before and after them the nearest boundary point
  // is on a sphere.
  const Vec3 d = s.b - s.a;
  const double length = d.norm();
  const Vec3 pa = p - s.a;
  if (!(length > 1e-12) || std::abs(s.ra - s.rb) >= length)
    return std::min(pa.norm() - s.ra, (p - s.b).norm() - s.rb);
  const Vec3 e = d / length;
  const double u = pa.dot(e);
  const double v = (pa - u * e).norm();
  const double sin_a = (s.ra - s.rb) / length;
  const double cos_a = std::sqrt(std::max(0.0, 1.0 - sin_a * sin_a));
  const double t = u * cos_a - v * sin_a;
  if (t < 0) return pa.norm() - s.ra;
  if (t > length * cos_a) return (p - s.b).norm() - s.rb;
  return u * sin_a + v * cos_a - s.ra;
}

std::vector<Strut> wire_struts(const WireNetwork& wire) {
  const size_t expected = wire.thickness_on == ThicknessOn::kNodes ? wire.positions.size() : wire.edges.size();
  if (wire.thickness_mm.size() != expected) throw InputError("wire network has no thicknesses");
  if (!(wire.cell_size_mm > 0)) throw InputError("wire network has no cell size");
  const double to_units = 2.0 / wire.cell_size_mm;
  std::vector<Strut> out;
  for (int e = 0; e < static_cast<int>(wire.edges.size()); ++e) {
    const auto r = edge_radii(wire, e, to_units);
    const Strut base{wire.positions[wire.edges[e][0]], wire.positions[wire.edges[e][1]], r[0], r[1]};
    const double grow = std::max(r[0], r[1]);
    for (int i = -1; i <= 1; ++i)
      for (int j = -1; j <= 1; ++j)
        for (int k = -1; k <= 1; ++k) {
          const Vec3 t(2.0 * i, 2.0 * j, 2.0 * k);
          Strut s{base.a + t, base.b + t, base.ra, base.rb};
          const Vec3 lo = s.a.cwiseMin(s.b).array() - grow, hi = s.a.cwiseMax(s.b).array() + grow;
          if ((lo.array() < 1.0).all() && (hi.array() > -1.0).all()) out.push_back(s);
        }
  }
  return out;
}

// Isosurface stuffing of the material in the base tetrahedron T at one resolution, for the
// distance field shifted by an offset (the material is {field < offset}).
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

CellMesh mesh_cell(const WireNetwork& wire, const CellMeshOptions& options) {
  if (wire.edges.empty()) throw InputError("wire network has no edges");
  check_symmetric(wire, 1e-7);
  const std::vector<Strut> all_struts = wire_struts(wire);
  double r_min = 1e30;
  for (const Strut& s : all_struts) r_min = std::min({r_min, s.ra, s.rb});
  if (!(r_min > 0)) throw InputError("wire network has a bar of zero thickness");

  CellMesh cell;
  cell.cell_size_mm = options.cell_size_mm > 0 ? options.cell_size_mm : wire.cell_size_mm;
  int n = options.resolution;
  if (n <= 0) {
    n = static_cast<int>(std::ceil(2.0 * options.cells_per_radius / r_min));
    n = std::max(8, n + (n % 2));
  }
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

  // Enclosed voids, on the full cell's grid at half the spacing, from values in T by symmetry.
  {
    const int side = D + 1;
    std::vector<double> half_grid(static_cast<size_t>(side) * side * side, 0.0);
    for (int I = 0; I <= D; ++I)
      for (int J = 0; J <= I; ++J)
        for (int K = 0; K <= J; ++K) half_grid[(static_cast<size_t>(I) * side + J) * side + K] = mesher.phi_at(I, J, K);
    const int g = 2 * D;
    std::vector<double> grid(static_cast<size_t>(g) * g * g);
    for (int i = 0; i < g; ++i)
      for (int j = 0; j < g; ++j)
        for (int k = 0; k < g; ++k) {
          std::array<int, 3> c{std::abs(i - D), std::abs(j - D), std::abs(k - D)};
          std::sort(c.begin(), c.end(), std::greater<>());
          grid[(static_cast<size_t>(i) * g + j) * g + k] = half_grid[(static_cast<size_t>(c[0]) * side + c[1]) * side + c[2]];
        }
    cell.enclosed_voids = count_enclosed_voids(grid, g);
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
    std::unordered_map<ExactKey, int, ExactKeyHash> node_of;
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
            const auto [it, fresh] = node_of.emplace(exact_key(p), static_cast<int>(nodes.size()));
            if (fresh) {
              nodes.push_back(p);
              origin.push_back(t[q]);
            }
            id = it->second;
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
    std::unordered_map<ExactKey, std::pair<int, Tri>, ExactKeyHash> faces;  // sorted ids → (count, outward face)
    faces.reserve(cell.tets.tets.size() * 3);
    for (const auto& t : cell.tets.tets) {
      constexpr int f[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};
      for (const auto& fi : f) {
        const Tri tri{t[fi[0]], t[fi[1]], t[fi[2]]};
        std::array<int, 3> k{tri[0], tri[1], tri[2]};
        std::sort(k.begin(), k.end());
        const ExactKey key{{static_cast<std::uint64_t>(k[0]), static_cast<std::uint64_t>(k[1]), static_cast<std::uint64_t>(k[2])}};
        ++faces.emplace(key, std::make_pair(0, tri)).first->second.first;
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

SurfaceCheck check_surface(const Mesh& surface) {
  SurfaceCheck c;
  surface_defects(surface, &c, nullptr);
  return c;
}

std::string TilingConnectivity::describe() const {
  if (connected()) return "";
  if (pieces != 1) return "the material is " + std::to_string(pieces) + " separate pieces in every cell";
  if (rank < 3)
    return std::string("the material of neighbouring cells does not connect (") +
           (rank == 0 ? "floating pieces" : rank == 1 ? "separate rods" : "separate layers") + ")";
  return "the tiling is " + std::to_string(index) + " interpenetrating networks that never touch";
}

TilingConnectivity material_connectivity(const CellMesh& cell) {
  const auto& nodes = cell.tets.nodes;
  const int n = static_cast<int>(nodes.size());
  const double s = cell.cell_size_mm, tol = 1e-9 * s;
  // Torus classes: coordinates on the max faces fold onto the min faces; shift = which folded.
  PointIndex index(tol);
  std::vector<int> cls(n);
  std::vector<std::array<int, 3>> shift(n);
  for (int v = 0; v < n; ++v) {
    Vec3 p = nodes[v];
    for (int a = 0; a < 3; ++a) {
      shift[v][a] = p[a] > s - tol ? 1 : 0;
      if (shift[v][a]) p[a] -= s;
    }
    cls[v] = index.insert(p);
  }
  const int nc = index.size();
  // Class graph from the tet edges, each with the lattice offset it crosses.
  std::vector<std::vector<std::pair<int, std::array<int, 3>>>> adj(nc);
  for (const auto& t : cell.tets.tets)
    for (int q = 0; q < 4; ++q)
      for (int r = q + 1; r < 4; ++r) {
        const int u = t[q], v = t[r];
        std::array<int, 3> d;
        for (int a = 0; a < 3; ++a) d[a] = shift[v][a] - shift[u][a];
        adj[cls[u]].push_back({cls[v], d});
        adj[cls[v]].push_back({cls[u], {-d[0], -d[1], -d[2]}});
      }
  TilingConnectivity out;
  std::vector<char> seen(nc, 0);
  std::vector<std::array<int, 3>> lift(nc);
  std::vector<std::array<long long, 3>> periods;
  std::vector<int> queue;
  for (int start = 0; start < nc; ++start) {
    if (seen[start] || adj[start].empty()) continue;
    ++out.pieces;
    seen[start] = 1;
    lift[start] = {0, 0, 0};
    queue.assign(1, start);
    for (size_t q = 0; q < queue.size(); ++q) {
      const int u = queue[q];
      for (const auto& [v, d] : adj[u]) {
        const std::array<int, 3> want{lift[u][0] + d[0], lift[u][1] + d[1], lift[u][2] + d[2]};
        if (!seen[v]) {
          seen[v] = 1;
          lift[v] = want;
          queue.push_back(v);
        } else if (out.pieces == 1 && want != lift[v]) {
          const std::array<long long, 3> p{want[0] - lift[v][0], want[1] - lift[v][1], want[2] - lift[v][2]};
          if (std::find(periods.begin(), periods.end(), p) == periods.end()) periods.push_back(p);
        }
      }
    }
  }
  // Rank and index of the period lattice: the gcd of all 3×3 minors is its index when nonzero.
  const auto det = [](const auto& a, const auto& b, const auto& c) {
    return a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) + a[2] * (b[0] * c[1] - b[1] * c[0]);
  };
  long long g = 0;
  const size_t np = periods.size();
  for (size_t i = 0; i < np; ++i)
    for (size_t j = i + 1; j < np; ++j)
      for (size_t k = j + 1; k < np; ++k) g = std::gcd(g, std::llabs(det(periods[i], periods[j], periods[k])));
  if (g != 0) {
    out.rank = 3;
    out.index = static_cast<int>(g);
  } else {
    // Rank 2 if two periods are independent, 1 if any period, else 0.
    bool two = false;
    for (size_t i = 0; i < np && !two; ++i)
      for (size_t j = i + 1; j < np && !two; ++j) {
        const auto& a = periods[i];
        const auto& b = periods[j];
        two = a[1] * b[2] != a[2] * b[1] || a[0] * b[2] != a[2] * b[0] || a[0] * b[1] != a[1] * b[0];
      }
    out.rank = two ? 2 : (np > 0 ? 1 : 0);
  }
  return out;
}

Mesh tile_surface(const CellMesh& cell, int nx, int ny, int nz) {
  const double s = cell.cell_size_mm;
  PointIndex index(1e-9 * s);
  std::vector<Tri> faces;
  faces.reserve(cell.surface.faces.size() * nx * ny * nz);
  std::vector<int> map(cell.surface.positions.size());
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j)
      for (int k = 0; k < nz; ++k) {
        const Vec3 shift(i * s, j * s, k * s);
        for (size_t v = 0; v < map.size(); ++v) map[v] = index.insert(cell.surface.positions[v] + shift);
        for (const Tri& f : cell.surface.faces) faces.push_back({map[f[0]], map[f[1]], map[f[2]]});
      }
  // Faces shared by two cells appear twice (once per side): drop both.
  std::unordered_map<ExactKey, int, ExactKeyHash> count;
  const auto key = [](const Tri& f) {
    std::array<int, 3> s{f[0], f[1], f[2]};
    std::sort(s.begin(), s.end());
    return ExactKey{{static_cast<std::uint64_t>(s[0]), static_cast<std::uint64_t>(s[1]), static_cast<std::uint64_t>(s[2])}};
  };
  for (const Tri& f : faces) ++count[key(f)];
  Mesh out;
  std::vector<int> used(index.size(), -1);
  for (const Tri& f : faces) {
    if (count[key(f)] != 1) continue;
    Tri g = f;
    for (int& v : g) {
      if (used[v] < 0) {
        used[v] = static_cast<int>(out.positions.size());
        out.positions.push_back(index.points()[v]);
      }
      v = used[v];
    }
    out.faces.push_back(g);
  }
  return out;
}

}  // namespace fabkit::texture
