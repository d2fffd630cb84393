#include "core/slicing.h"

#include <cmath>

#include "core/error.h"

namespace fabkit {
namespace {

struct Segment {
  int from_edge;  // crossing edge where the segment starts
  int to_edge;    // crossing edge where it ends
  int face;
};

// Crossing point of edge e. An on-plane endpoint (distance exactly 0) is returned as is, so all
// crossings at that vertex compare equal and are merged later.
Vec3 edge_crossing(const Mesh& mesh, const Topology& topo, const std::vector<double>& dist, int e) {
  const int a = topo.edges[e][0], b = topo.edges[e][1];
  if (dist[a] == 0.0) return mesh.positions[a];
  if (dist[b] == 0.0) return mesh.positions[b];
  const double t = dist[a] / (dist[a] - dist[b]);
  return mesh.positions[a] + t * (mesh.positions[b] - mesh.positions[a]);
}

// One segment per triangle whose vertices are not all on one side. Walking the face's edges
// counter-clockwise, the segment starts on the edge going + → − and ends on the edge going − → +;
// that is the direction n × N_f (material on the left, seen from +n).
std::vector<Segment> crossing_segments(const Mesh& mesh, const Topology& topo,
                                       const std::vector<char>& positive) {
  std::vector<Segment> segments;
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const Tri& t = mesh.faces[f];
    Segment seg{-1, -1, f};
    for (int k = 0; k < 3; ++k) {
      const bool from = positive[t[k]], to = positive[t[(k + 1) % 3]];
      if (from && !to) seg.from_edge = topo.face_edges[f][k];
      if (!from && to) seg.to_edge = topo.face_edges[f][k];
    }
    if (seg.from_edge >= 0) segments.push_back(seg);
  }
  return segments;
}

// Drops consecutive equal points together with the zero-length segment before each, then closes
// the loop by dropping the repeated first point.
Polyline3 clean_chain(const std::vector<Vec3>& points, const std::vector<int>& faces, bool closed) {
  Polyline3 out;
  out.closed = closed;
  out.points.push_back(points[0]);
  for (std::size_t i = 1; i < points.size(); ++i) {
    if (points[i] == out.points.back()) continue;
    out.points.push_back(points[i]);
    out.faces.push_back(faces[i - 1]);
  }
  if (closed && out.points.size() > 1 && out.points.back() == out.points.front())
    out.points.pop_back();
  return out;
}

}  // namespace

std::vector<Polyline3> slice_plane(const Mesh& mesh, const Topology& topology,
                                   const Vec3& plane_point, const Vec3& plane_normal) {
  const double len = plane_normal.norm();
  if (!(len > 0.0) || !std::isfinite(len))
    throw InputError("slice_plane: plane normal must be a non-zero finite vector");
  FABKIT_ASSERT(topology.face_edges.size() == mesh.faces.size(),
                "topology does not belong to this mesh");
  const Vec3 n = plane_normal / len;
  std::vector<double> dist(mesh.positions.size());
  std::vector<char> positive(mesh.positions.size());
  for (std::size_t v = 0; v < dist.size(); ++v) {
    dist[v] = n.dot(mesh.positions[v] - plane_point);
    positive[v] = dist[v] >= 0.0;  // the symbolic perturbation: 0 counts as +
  }
  const std::vector<Segment> segments = crossing_segments(mesh, topology, positive);

  // Per crossing edge: the segments leaving it (CSR) and how many still arrive at it.
  const int ne = topology.num_edges();
  std::vector<int> out_offsets(ne + 1, 0), remaining_in(ne, 0);
  for (const Segment& s : segments) {
    ++out_offsets[s.from_edge + 1];
    ++remaining_in[s.to_edge];
  }
  for (int e = 0; e < ne; ++e) out_offsets[e + 1] += out_offsets[e];
  std::vector<int> out_list(segments.size()), cursor(out_offsets.begin(), out_offsets.end() - 1);
  for (std::size_t i = 0; i < segments.size(); ++i) out_list[cursor[segments[i].from_edge]++] = i;
  std::vector<int> next_out(out_offsets.begin(), out_offsets.end() - 1);  // first unused
  auto remaining_out = [&](int e) { return out_offsets[e + 1] - next_out[e]; };

  std::vector<Polyline3> result;
  auto walk = [&](int start_edge, bool may_close) {
    std::vector<Vec3> points{edge_crossing(mesh, topology, dist, start_edge)};
    std::vector<int> faces;
    int edge = start_edge;
    while (remaining_out(edge) > 0) {
      const Segment& s = segments[out_list[next_out[edge]++]];
      --remaining_in[s.to_edge];
      points.push_back(edge_crossing(mesh, topology, dist, s.to_edge));
      faces.push_back(s.face);
      edge = s.to_edge;
      if (may_close && edge == start_edge) break;
    }
    Polyline3 chain = clean_chain(points, faces, may_close && edge == start_edge);
    if (chain.points.size() > 1) result.push_back(std::move(chain));
  };
  // Open chains first: they start where more segments leave an edge than arrive (a boundary
  // edge on a manifold mesh). What is left is a union of cycles.
  for (int e = 0; e < ne; ++e)
    while (remaining_out(e) > remaining_in[e]) walk(e, false);
  for (int e = 0; e < ne; ++e)
    while (remaining_out(e) > 0) walk(e, true);
  return result;
}

std::vector<Polyline3> slice_plane(const Mesh& mesh, const Vec3& plane_point,
                                   const Vec3& plane_normal) {
  return slice_plane(mesh, build_topology(mesh), plane_point, plane_normal);
}

double polyline_length(const Polyline3& polyline) {
  const auto& p = polyline.points;
  double length = 0.0;
  for (std::size_t i = 1; i < p.size(); ++i) length += (p[i] - p[i - 1]).norm();
  if (polyline.closed && p.size() > 1) length += (p.front() - p.back()).norm();
  return length;
}

}  // namespace fabkit
