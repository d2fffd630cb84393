#include "joinery/regularize.h"

#include <algorithm>
#include <cmath>

#include "core/slicing.h"
#include "core/spatial.h"

namespace fabkit::joinery {

namespace {

double point_segment(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double l2 = ab.squaredNorm();
  const double t = l2 > 0 ? std::clamp((p - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

// Arclength parameter along a polyline of the point nearest to p.
double parameter(const Polyline3& c, const Vec3& p) {
  double best = 1e300, best_s = 0, s = 0;
  const size_t m = c.points.size();
  for (size_t i = 0; i + (c.closed ? 0 : 1) < m; ++i) {
    const Vec3& a = c.points[i];
    const Vec3& b = c.points[(i + 1) % m];
    const Vec3 ab = b - a;
    const double l2 = ab.squaredNorm();
    const double t = l2 > 0 ? std::clamp((p - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
    const double d = (a + t * ab - p).squaredNorm();
    if (d < best) {
      best = d;
      best_s = s + t * std::sqrt(l2);
    }
    s += std::sqrt(l2);
  }
  return best_s;
}

// The point at arclength s along a polyline.
Vec3 point_at(const Polyline3& c, double s) {
  const size_t m = c.points.size();
  for (size_t i = 0; i + (c.closed ? 0 : 1) < m; ++i) {
    const Vec3& a = c.points[i];
    const Vec3& b = c.points[(i + 1) % m];
    const double len = (b - a).norm();
    if (s <= len) return len > 0 ? Vec3(a + (s / len) * (b - a)) : a;
    s -= len;
  }
  return c.closed ? c.points.front() : c.points.back();
}

int nearest(const Polyline3& c, const Vec3& p) {
  int best = 0;
  for (int i = 1; i < static_cast<int>(c.points.size()); ++i)
    if ((c.points[i] - p).squaredNorm() < (c.points[best] - p).squaredNorm()) best = i;
  return best;
}

struct Crossing {
  int other;
  Vec3 point;
};

// Per trace: its crossings with the others, sorted along it.
std::vector<std::vector<std::pair<double, Crossing>>> crossings_along(const std::vector<Trace>& traces, double tol) {
  const int n = static_cast<int>(traces.size());
  std::vector<std::vector<std::pair<double, Crossing>>> out(n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      if (i == j) continue;
      for (const Vec3& x : trace_crossings(traces[i], traces[j], tol))
        out[i].push_back({parameter(traces[i].curve, x), {j, x}});
    }
  for (auto& list : out)
    std::sort(list.begin(), list.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  return out;
}

// `along` with the crossings of trace k found again (k's own list and k's entries on the others).
std::vector<std::vector<std::pair<double, Crossing>>> update_along(
    std::vector<std::vector<std::pair<double, Crossing>>> along, const std::vector<Trace>& traces, int k, double tol) {
  const int n = static_cast<int>(traces.size());
  along[k].clear();
  for (int j = 0; j < n; ++j) {
    if (j == k) continue;
    auto& list = along[j];
    list.erase(std::remove_if(list.begin(), list.end(), [k](const auto& e) { return e.second.other == k; }), list.end());
    for (const Vec3& x : trace_crossings(traces[j], traces[k], tol)) list.push_back({parameter(traces[j].curve, x), {k, x}});
    std::sort(list.begin(), list.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    for (const Vec3& x : trace_crossings(traces[k], traces[j], tol))
      along[k].push_back({parameter(traces[k].curve, x), {j, x}});
  }
  std::sort(along[k].begin(), along[k].end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  return along;
}

// The pairs of traces that cross (for the "same crossings" check).
std::vector<std::pair<int, int>> crossing_pairs(const std::vector<std::vector<std::pair<double, Crossing>>>& along) {
  std::vector<std::pair<int, int>> pairs;
  for (int i = 0; i < static_cast<int>(along.size()); ++i)
    for (const auto& [s, c] : along[i]) pairs.push_back({std::min(i, c.other), std::max(i, c.other)});
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  return pairs;
}

double cv(const std::vector<double>& v) {
  if (v.size() < 2) return 0.0;
  double mean = 0, var = 0;
  for (double x : v) mean += x;
  mean /= v.size();
  for (double x : v) var += (x - mean) * (x - mean);
  return mean > 0 ? std::sqrt(var / v.size()) / mean : 0.0;
}

}  // namespace

std::vector<double> intersection_spacings(const std::vector<Trace>& traces, double tol) {
  std::vector<double> out;
  for (const auto& list : crossings_along(traces, tol))
    for (size_t k = 0; k + 1 < list.size(); ++k) out.push_back((list[k + 1].second.point - list[k].second.point).norm());
  return out;
}

Trace retrace(const Mesh& mesh, const Topology& topology, const Trace& trace, const SlicePlane& plane) {
  Trace t = trace;
  t.plane = plane;
  t.curve = Polyline3{};
  t.start_point = plane.to_3d(plane.to_2d(trace.start_point));
  const auto loops = slice_plane(mesh, topology, plane.origin, plane.normal());
  const Polyline3* loop = nullptr;
  double best = 1e300;
  for (const Polyline3& l : loops)
    for (size_t i = 0; i < l.points.size(); ++i) {
      const double d = point_segment(t.start_point, l.points[i], l.points[(i + 1) % l.points.size()]);
      if (d < best) {
        best = d;
        loop = &l;
      }
    }
  if (!loop || loop->points.size() < 2) return t;
  if (trace.closed && loop->closed) {
    t.curve = *loop;
    t.closed = true;
  } else {
    const int m = static_cast<int>(loop->points.size());
    const int i0 = nearest(*loop, trace.curve.points.front());
    const int i1 = nearest(*loop, trace.curve.points.back());
    const int is = nearest(*loop, t.start_point);
    // Of the two ways from i0 to i1 round a closed loop, the one through the start.
    const auto walk = [&](int dir) {
      std::vector<Vec3> pts;
      bool through = false;
      for (int i = i0, c = 0; c <= m; ++c, i = ((i + dir) % m + m) % m) {
        pts.push_back(loop->points[i]);
        through = through || i == is;
        if (i == i1) break;
        if (!loop->closed && ((dir > 0 && i == m - 1) || (dir < 0 && i == 0))) return std::make_pair(false, pts);
      }
      return std::make_pair(through, pts);
    };
    auto [ok_fwd, fwd] = walk(1);
    auto [ok_bwd, bwd] = walk(-1);
    t.curve.points = ok_fwd || !ok_bwd ? fwd : bwd;
    t.curve.closed = false;
    t.closed = false;
  }
  t.length = polyline_length(t.curve);
  return t;
}

RegularizeResult regularize_traces(const Mesh& mesh, const Topology& topology, Sampling& sampling,
                                   const RegularizeOptions& options, const HeatGeodesicSolver* geodesic) {
  RegularizeResult result;
  auto& traces = sampling.traces;
  const int n = static_cast<int>(traces.size());
  const double r = options.radius_mm, tol = options.crossing_tol_mm;
  result.spacing_cv_before = cv(intersection_spacings(traces, tol));
  // Distribution constraints (§3.4.2) for trace k against the others: Euclidean distance first
  // (never larger than geodesic, so passing it is enough); where it fails, the geodesic distance
  // from the pre-factored heat solver decides (when one is given).
  const SpatialIndex index(mesh);
  const auto nearest_vertex = [&](const Vec3& x) {
    const Tri& f = mesh.faces[index.closest_point(x).face];
    int best = f[0];
    for (int v : {f[1], f[2]})
      if ((mesh.positions[v] - x).squaredNorm() < (mesh.positions[best] - x).squaredNorm()) best = v;
    return best;
  };
  const auto valid = [&](const std::vector<Trace>& ts, int k,
                         const std::vector<std::vector<std::pair<double, Crossing>>>& along) {
    std::vector<Vec3> all;
    for (const auto& list : along)
      for (const auto& [s, c] : list) all.push_back(c.point);
    // Intersections pairwise farther than r (each appears on both traces, found within the
    // crossing tolerance of each other: skip that twin).
    for (const auto& [s, c] : along[k]) {
      std::vector<Vec3> close;
      for (const Vec3& y : all) {
        const double d = (y - c.point).norm();
        if (d > 2.0 * tol && d <= r) close.push_back(y);
      }
      if (close.empty()) continue;
      if (!geodesic) return false;
      const Eigen::VectorXd g = geodesic->distance(nearest_vertex(c.point));
      for (const Vec3& y : close)
        if (g[nearest_vertex(y)] <= r) return false;
    }
    // Trace k farther than r from every other trace except within r of their intersections.
    const auto near_crossing = [&](const Vec3& x, int j) {
      for (const auto& [s, c] : along[k])
        if ((x - c.point).norm() < r) return true;
      for (const auto& [s, c] : along[j])
        if (c.other == k && (x - c.point).norm() < r) return true;
      return false;
    };
    std::vector<std::pair<int, Vec3>> close;  // (other trace, point of k)
    for (int j = 0; j < static_cast<int>(ts.size()); ++j) {
      if (j == k) continue;
      for (const Vec3& x : ts[k].curve.points) {
        if (near_crossing(x, j)) continue;
        for (size_t q = 0; q + 1 < ts[j].curve.points.size(); ++q)
          if (point_segment(x, ts[j].curve.points[q], ts[j].curve.points[q + 1]) < r) {
            close.push_back({j, x});
            break;
          }
      }
    }
    if (close.empty()) return true;
    if (!geodesic) return false;
    // Geodesic distance from trace k (multi-source from its points' nearest vertices).
    std::vector<int> sources;
    for (const Vec3& x : ts[k].curve.points) sources.push_back(nearest_vertex(x));
    std::sort(sources.begin(), sources.end());
    sources.erase(std::unique(sources.begin(), sources.end()), sources.end());
    const Eigen::VectorXd g = geodesic->distance(sources);
    for (int j = 0; j < static_cast<int>(ts.size()); ++j) {
      if (j == k) continue;
      for (const Vec3& y : ts[j].curve.points) {
        bool exempt = false;
        for (const auto& [s, c] : along[j]) exempt = exempt || (c.other == k && (y - c.point).norm() < r);
        for (const auto& [s, c] : along[k]) exempt = exempt || (y - c.point).norm() < r;
        if (!exempt && g[nearest_vertex(y)] < r) return false;
      }
    }
    return true;
  };
  for (int pass = 0; pass < options.max_passes; ++pass) {
    ++result.passes;
    auto along = crossings_along(traces, tol);
    const auto pairs = crossing_pairs(along);
    // Optimal position of each crossing c of i with j along j: the midpoint of its neighbours
    // on j (crossings or j's ends). The displacement asked of trace i: the mean, over its
    // crossings, of the optimal offsets' components along i's normal.
    double largest = 0.0;
    for (int i = 0; i < n; ++i) {
      if (along[i].empty()) continue;
      const Vec3 normal = traces[i].plane.normal();
      double shift = 0.0;
      int count = 0;
      for (const auto& [si, c] : along[i]) {
        const auto& on_j = along[c.other];
        const Trace& tj = traces[c.other];
        int at = -1;
        for (int q = 0; q < static_cast<int>(on_j.size()); ++q)
          if (on_j[q].second.other == i && (on_j[q].second.point - c.point).norm() < 2 * tol) at = q;
        if (at < 0) continue;
        // Along j (arclength): the optimal position is halfway between the neighbours (the point
        // minimizing the squared distances to them along the trace, §3.4.5).
        const int m = static_cast<int>(on_j.size());
        const double total = polyline_length(tj.curve);
        const double here = on_j[at].first;
        double prev, next;
        if (tj.closed) {
          if (m < 2) continue;
          prev = on_j[(at + m - 1) % m].first;
          next = on_j[(at + 1) % m].first;
          if (prev >= here) prev -= total;
          if (next <= here) next += total;
        } else {
          prev = at > 0 ? on_j[at - 1].first : 0.0;
          next = at + 1 < m ? on_j[at + 1].first : total;
        }
        double mid = 0.5 * (prev + next);
        if (tj.closed) mid = std::fmod(mid + total, total);
        shift += (point_at(tj.curve, mid) - c.point).dot(normal);
        ++count;
      }
      if (count == 0) continue;
      const double delta = options.step * shift / count;
      if (std::abs(delta) < 1e-3) continue;
      SlicePlane moved = traces[i].plane;
      moved.origin += delta * normal;
      Trace candidate = retrace(mesh, topology, traces[i], moved);
      if (candidate.curve.points.size() < 2) {
        ++result.refused;
        continue;
      }
      std::vector<Trace> trial = traces;
      trial[i] = candidate;
      const auto trial_along = update_along(along, trial, i, tol);
      if (crossing_pairs(trial_along) != pairs || !valid(trial, i, trial_along)) {
        ++result.refused;
        continue;
      }
      traces = std::move(trial);
      along = trial_along;
      largest = std::max(largest, std::abs(delta));
      ++result.moves;
    }
    if (largest < options.stop_mm) break;
  }
  // Intersections of the sampling follow the moved traces.
  sampling.intersections.clear();
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      const double angle = std::acos(std::min(1.0, std::abs(traces[i].plane.normal().dot(traces[j].plane.normal()))));
      for (const Vec3& x : trace_crossings(traces[i], traces[j], tol)) sampling.intersections.push_back({j, i, x, angle});
    }
  result.spacing_cv_after = cv(intersection_spacings(traces, tol));
  return result;
}

}  // namespace fabkit::joinery
