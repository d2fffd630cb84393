#include "joinery/sampling.h"

#include <algorithm>
#include <numbers>
#include <set>
#include <cmath>
#include <unordered_map>

#include "core/error.h"

namespace fabkit::joinery {

namespace {

double point_segment_distance(const Vec3& x, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double l2 = ab.squaredNorm();
  const double t = l2 > 0 ? std::clamp((x - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
  return (a + t * ab - x).norm();
}

// Nearest mesh vertex of a point (uniform grid of the vertices).
class VertexGrid {
 public:
  VertexGrid(const Mesh& mesh, double cell) : mesh_(mesh), cell_(cell) {
    for (int v = 0; v < mesh.num_vertices(); ++v) buckets_[key(cell_of(mesh.positions[v]))].push_back(v);
  }
  int nearest(const Vec3& p) const {
    const auto c = cell_of(p);
    int best = -1;
    double best_d = 1e300;
    for (int ring = 1; best < 0 && ring < 64; ring *= 2)
      for (int i = -ring; i <= ring; ++i)
        for (int j = -ring; j <= ring; ++j)
          for (int k = -ring; k <= ring; ++k) {
            const auto it = buckets_.find(key({c[0] + i, c[1] + j, c[2] + k}));
            if (it == buckets_.end()) continue;
            for (int v : it->second) {
              const double d = (mesh_.positions[v] - p).squaredNorm();
              if (d < best_d) {
                best_d = d;
                best = v;
              }
            }
          }
    return best;
  }

 private:
  std::array<long long, 3> cell_of(const Vec3& p) const {
    return {static_cast<long long>(std::floor(p.x() / cell_)), static_cast<long long>(std::floor(p.y() / cell_)),
            static_cast<long long>(std::floor(p.z() / cell_))};
  }
  static std::uint64_t key(const std::array<long long, 3>& c) {
    return (static_cast<std::uint64_t>(c[0] & 0x1fffff) << 42) | (static_cast<std::uint64_t>(c[1] & 0x1fffff) << 21) |
           static_cast<std::uint64_t>(c[2] & 0x1fffff);
  }
  const Mesh& mesh_;
  double cell_;
  std::unordered_map<std::uint64_t, std::vector<int>> buckets_;
};

double plane_angle(const Trace& a, const Trace& b) {
  return std::acos(std::clamp(std::abs(a.plane.normal().dot(b.plane.normal())), 0.0, 1.0));
}

}  // namespace

std::vector<Vec3> trace_crossings(const Trace& a, const Trace& b, double tol) {
  std::vector<Vec3> out;
  const auto& pa = a.curve.points;
  const auto& pb = b.curve.points;
  if (pa.size() < 2 || pb.size() < 2) return out;
  const Vec3 n = b.plane.normal(), o = b.plane.origin;
  const size_t na = a.curve.closed ? pa.size() : pa.size() - 1;
  const size_t nb = b.curve.closed ? pb.size() : pb.size() - 1;
  for (size_t i = 0; i < na; ++i) {
    const Vec3& p = pa[i];
    const Vec3& q = pa[(i + 1) % pa.size()];
    const double sp = (p - o).dot(n), sq = (q - o).dot(n);
    if ((sp < 0) == (sq < 0)) continue;
    const Vec3 x = p + (sp / (sp - sq)) * (q - p);
    double d = 1e300;
    for (size_t j = 0; j < nb && d > tol; ++j) d = std::min(d, point_segment_distance(x, pb[j], pb[(j + 1) % pb.size()]));
    if (d > tol) continue;
    bool duplicate = false;
    for (const Vec3& y : out) duplicate = duplicate || (y - x).norm() < tol;
    if (!duplicate) out.push_back(x);
  }
  return out;
}

Sampling sample_traces(const Mesh& mesh, const Topology& topology, const std::vector<Vec3>& field,
                       const HeatGeodesicSolver& geodesic, const SamplingOptions& options) {
  if (!(options.radius_mm > 0)) throw InputError("sampling: the radius must be positive");
  const double r = options.radius_mm;
  double mean_edge = 0.0;
  for (const auto& e : topology.edges) mean_edge += (mesh.positions[e[0]] - mesh.positions[e[1]]).norm();
  mean_edge /= std::max<size_t>(1, topology.edges.size());
  const double tol = std::max(mean_edge, 1e-6);
  const VertexGrid grid(mesh, std::max(mean_edge, 1e-6));

  // Candidates, longest first (thesis §3.4.4: two per face, priority = length).
  std::vector<Trace> candidates;
  const int stride = std::max(1, options.face_stride);
  for (int f = 0; f < mesh.num_faces(); f += stride)
    for (int arm : {0, 1}) {
      Trace t = trace_from_face(mesh, topology, field, f, arm, options.trace);
      if (t.length > r && t.curve.points.size() >= 2) candidates.push_back(std::move(t));
    }
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const Trace& a, const Trace& b) { return a.length > b.length; });
  Sampling s;
  s.candidates = static_cast<int>(candidates.size());
  if (candidates.empty()) return s;

  const int nv = mesh.num_vertices();
  Eigen::VectorXd to_intersections = Eigen::VectorXd::Constant(nv, 1e300);
  Eigen::VectorXd to_traces = Eigen::VectorXd::Constant(nv, 1e300);
  const auto vertices_of = [&](const std::vector<Vec3>& points) {
    std::vector<int> v;
    for (const Vec3& p : points) v.push_back(grid.nearest(p));
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
    return v;
  };
  const auto place = [&](Trace&& t, const std::vector<TraceIntersection>& meets) {
    const int id = static_cast<int>(s.traces.size());
    std::vector<Vec3> points;
    for (TraceIntersection m : meets) {
      m.a = id;
      s.intersections.push_back(m);
      points.push_back(m.point);
    }
    // One solve per intersection: a multi-source heat solve is pinned to 0 at one source only and
    // can sit well above 0 at the others, which would let later intersections come too close.
    for (int v : vertices_of(points)) to_intersections = to_intersections.cwiseMin(geodesic.distance(v));
    to_traces = to_traces.cwiseMin(geodesic.distance(vertices_of(t.curve.points)));
    s.traces.push_back(std::move(t));
  };

  std::vector<char> used(candidates.size(), 0);
  std::vector<std::set<int>> adjacency(1);  // placed traces that cross
  used[0] = 1;
  place(std::move(candidates[0]), {});
  const double fit = std::numbers::pi / 2 - options.delta_rad;
  for (bool added = true; added && static_cast<int>(s.traces.size()) < options.max_slices;) {
    added = false;
    for (size_t c = 0; c < candidates.size() && static_cast<int>(s.traces.size()) < options.max_slices; ++c) {
      if (used[c]) continue;
      const Trace& t = candidates[c];
      // Its intersections with the placed traces; stability needs a perfect fit among them.
      std::vector<TraceIntersection> meets;
      bool stable = false;
      for (int j = 0; j < static_cast<int>(s.traces.size()); ++j) {
        const double angle = plane_angle(t, s.traces[j]);
        for (const Vec3& x : trace_crossings(t, s.traces[j], tol)) {
          meets.push_back({-1, j, x, angle});
          stable = stable || angle >= fit;
        }
      }
      // Or locked in a rigid substructure (§3.3.1, §3.4.3): a triangle t–j–k of placed slices
      // that meet each other, or a four-cycle t–j–l–k, with pairwise non-parallel intersection
      // lines (a non-orthogonal slit is a hinge; three or four hinges in general position lock).
      int how = stable ? 1 : 0;
      if (!stable && options.rigid_substructures) {
        std::vector<int> met;
        for (const auto& m : meets) met.push_back(m.b);
        std::sort(met.begin(), met.end());
        met.erase(std::unique(met.begin(), met.end()), met.end());
        const auto line = [&](int a, int b) {
          return Vec3(s.traces[a].plane.normal().cross(s.traces[b].plane.normal()));
        };
        const auto line_t = [&](int j) { return Vec3(t.plane.normal().cross(s.traces[j].plane.normal())); };
        const auto apart = [&](const std::vector<Vec3>& lines) {
          for (size_t x = 0; x < lines.size(); ++x)
            for (size_t y = x + 1; y < lines.size(); ++y) {
              const double c = std::abs(lines[x].normalized().dot(lines[y].normalized()));
              if (std::acos(std::min(1.0, c)) < options.delta_rad) return false;
            }
          return true;
        };
        for (size_t x = 0; x < met.size() && !stable; ++x)
          for (size_t y = x + 1; y < met.size() && !stable; ++y) {
            const int j = met[x], k = met[y];
            if (adjacency[j].count(k) && apart({line_t(j), line_t(k), line(j, k)})) {
              stable = true;
              how = 2;
            }
            for (int l : adjacency[j]) {
              if (stable || l == k || !adjacency[k].count(l)) continue;
              if (apart({line_t(j), line(j, l), line(l, k), line_t(k)})) {
                stable = true;
                how = 3;
              }
            }
          }
      }
      if (!stable) continue;
      // Distribution: new intersections farther than r from the old ones and from each other.
      bool ok = true;
      for (size_t i = 0; i < meets.size() && ok; ++i) {
        ok = to_intersections[grid.nearest(meets[i].point)] > r;
        for (size_t k = 0; k < i && ok; ++k) ok = (meets[i].point - meets[k].point).norm() > r;
      }
      // ... and the trace farther than r from the placed ones, except within r of its intersections.
      for (size_t i = 0; i < t.curve.points.size() && ok; ++i) {
        const Vec3& x = t.curve.points[i];
        if (to_traces[grid.nearest(x)] >= r) continue;
        bool near = false;
        for (const auto& m : meets) near = near || (x - m.point).norm() < r;
        ok = near;
      }
      if (!ok) continue;
      used[c] = 1;
      for (const auto& m : meets) {
        adjacency[m.b].insert(static_cast<int>(s.traces.size()));
      }
      adjacency.emplace_back();
      for (const auto& m : meets) adjacency.back().insert(m.b);
      (how == 1 ? s.stable_by_fit : how == 2 ? s.stable_by_triangle : s.stable_by_four_cycle)++;
      place(Trace(t), meets);
      added = true;
    }
  }
  return s;
}

}  // namespace fabkit::joinery
