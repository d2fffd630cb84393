#include "joinery/slice_graph.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include "core/error.h"

namespace fabkit::joinery {

namespace {

std::vector<std::vector<int>> incident_edges(int n, const std::vector<GraphEdge>& edges) {
  std::vector<std::vector<int>> inc(n);
  for (int e = 0; e < static_cast<int>(edges.size()); ++e) {
    if (edges[e].a < 0 || edges[e].a >= n || edges[e].b < 0 || edges[e].b >= n || edges[e].a == edges[e].b)
      throw InputError("slice graph: edge " + std::to_string(e) + " has bad endpoints");
    inc[edges[e].a].push_back(e);
    inc[edges[e].b].push_back(e);
  }
  return inc;
}

// Tail (the slice that plugs) and head of edge e under an orientation.
int tail(const GraphEdge& e, bool forward) { return forward ? e.a : e.b; }
int head(const GraphEdge& e, bool forward) { return forward ? e.b : e.a; }

}  // namespace

double line_angle(const Vec3& u, const Vec3& v) {
  const double c = std::abs(u.normalized().dot(v.normalized()));
  return std::acos(std::min(1.0, c));
}

double divergence(const std::vector<Vec3>& segments) {
  if (segments.size() < 2) return 0.0;
  double best = 1e300;
  for (size_t i = 0; i < segments.size(); ++i) {
    double worst = 0.0;
    for (size_t j = 0; j < segments.size(); ++j)
      if (j != i) worst = std::max(worst, line_angle(segments[i], segments[j]));
    best = std::min(best, worst);
  }
  return best;
}

std::vector<int> find_sink_set(int n, const std::vector<GraphEdge>& edges, const SinkSetOptions& options) {
  if (n <= 0) return {};
  const auto inc = incident_edges(n, edges);
  std::vector<std::vector<int>> adj(n);
  for (const GraphEdge& e : edges) {
    adj[e.a].push_back(e.b);
    adj[e.b].push_back(e.a);
  }
  std::mt19937_64 rng(options.seed);
  std::vector<int> order(n), best, chosen;
  std::iota(order.begin(), order.end(), 0);
  std::vector<int> blocked(n, 0);  // try number that blocked it
  std::vector<char> is_forced(n, 0);
  for (int v : options.forced) {
    if (v < 0 || v >= n) throw InputError("sink set: node " + std::to_string(v) + " does not exist");
    is_forced[v] = 1;
  }
  for (const GraphEdge& e : edges)
    if (is_forced[e.a] && is_forced[e.b])
      throw InputError("sink set: " + std::to_string(e.a) + " and " + std::to_string(e.b) +
                       " intersect, so they cannot both be sinks");
  int best_score = -1;
  const int tries = std::all_of(is_forced.begin(), is_forced.end(), [](char c) { return c != 0; }) ? 1 : options.tries;
  for (int t = 1; t <= std::max(1, tries); ++t) {
    for (int i = n - 1; i > 0; --i) std::swap(order[i], order[std::uniform_int_distribution<int>(0, i)(rng)]);
    chosen.clear();
    int score = 0;
    for (int v : options.forced) {
      if (blocked[v] == t) continue;
      chosen.push_back(v);
      score += static_cast<int>(inc[v].size());
      blocked[v] = t;
      for (int w : adj[v]) blocked[w] = t;
    }
    for (int v : order) {
      if (blocked[v] == t) continue;
      chosen.push_back(v);
      score += static_cast<int>(inc[v].size());
      blocked[v] = t;
      for (int w : adj[v]) blocked[w] = t;
    }
    if (score > best_score) {
      best_score = score;
      best = chosen;
    }
  }
  std::sort(best.begin(), best.end());
  return best;
}

std::vector<double> SliceGraph::node_divergence(const std::vector<char>& orientation) const {
  std::vector<std::vector<Vec3>> out(n);
  for (size_t e = 0; e < edges.size(); ++e) out[tail(edges[e], orientation[e])].push_back(edges[e].direction);
  std::vector<double> d(n);
  for (int v = 0; v < n; ++v) d[v] = divergence(out[v]);
  return d;
}

std::vector<int> SliceGraph::topological_order() const {
  // A node comes after every node it plugs onto: arcs tail → head become "head before tail".
  std::vector<int> pending(n, 0);
  std::vector<std::vector<int>> after(n);
  for (size_t e = 0; e < edges.size(); ++e) {
    const int t = tail(edges[e], forward[e]), h = head(edges[e], forward[e]);
    ++pending[t];
    after[h].push_back(t);
  }
  std::vector<int> order;
  for (int v = 0; v < n; ++v)
    if (pending[v] == 0) order.push_back(v);
  for (size_t i = 0; i < order.size(); ++i)
    for (int t : after[order[i]])
      if (--pending[t] == 0) order.push_back(t);
  if (static_cast<int>(order.size()) != n) return {};
  return order;
}

bool SliceGraph::acyclic() const { return n == 0 || !topological_order().empty(); }

SliceGraph build_slice_graph(int n, const std::vector<GraphEdge>& edges, const GraphOptions& options) {
  SliceGraph g;
  g.n = n;
  g.edges = edges;
  const auto inc = incident_edges(n, edges);
  g.sink.assign(n, 0);
  if (!options.fixed_sinks.empty()) {
    if (static_cast<int>(options.fixed_sinks.size()) != n) throw InputError("slice graph: fixed_sinks needs one flag per node");
    for (const GraphEdge& e : edges)
      if (options.fixed_sinks[e.a] && options.fixed_sinks[e.b]) throw InputError("slice graph: two fixed sinks intersect");
    for (int v = 0; v < n; ++v) g.sink[v] = options.fixed_sinks[v] != 0;
  } else {
    for (int v : find_sink_set(n, edges, options.sinks)) g.sink[v] = 1;
  }
  // Initial order of the non-sinks: by the largest angle between any two of their segments.
  std::vector<double> spread(n, 0.0);
  for (int v = 0; v < n; ++v)
    for (int e : inc[v])
      for (int f : inc[v]) spread[v] = std::max(spread[v], line_angle(edges[e].direction, edges[f].direction));
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int x, int y) {
    if (g.sink[x] != g.sink[y]) return g.sink[x] > g.sink[y];
    return spread[x] < spread[y];
  });
  std::vector<int> rank(n);
  for (int i = 0; i < n; ++i) rank[order[i]] = i;
  g.forward.resize(edges.size());
  for (size_t e = 0; e < edges.size(); ++e) g.forward[e] = rank[edges[e].a] > rank[edges[e].b];  // later plugs onto earlier

  // Greedy flips.
  std::vector<std::vector<int>> outgoing(n);
  const auto rebuild_outgoing = [&] {
    for (auto& o : outgoing) o.clear();
    for (size_t e = 0; e < edges.size(); ++e) outgoing[tail(edges[e], g.forward[e])].push_back(static_cast<int>(e));
  };
  const auto node_div = [&](int v, int flipped) {
    std::vector<Vec3> segs;
    for (int e : inc[v]) {
      const bool fw = e == flipped ? !g.forward[e] : g.forward[e];
      if (tail(edges[e], fw) == v) segs.push_back(edges[e].direction);
    }
    return divergence(segs);
  };
  // Whether `to` is reachable from `from` along arcs, not using arc `skip`.
  std::vector<int> seen(n, 0);
  int stamp = 0;
  const auto reaches = [&](int from, int to, int skip) {
    ++stamp;
    std::vector<int> stack = {from};
    seen[from] = stamp;
    while (!stack.empty()) {
      const int v = stack.back();
      stack.pop_back();
      if (v == to) return true;
      for (int e : outgoing[v]) {
        if (e == skip) continue;
        const int w = head(edges[e], g.forward[e]);
        if (seen[w] != stamp) {
          seen[w] = stamp;
          stack.push_back(w);
        }
      }
    }
    return false;
  };
  rebuild_outgoing();
  for (int flips = 0; flips < options.max_flips; ++flips) {
    std::vector<std::pair<double, int>> gains;
    for (int e = 0; e < static_cast<int>(edges.size()); ++e) {
      const int t = tail(edges[e], g.forward[e]), h = head(edges[e], g.forward[e]);
      if (g.sink[h]) continue;  // the head would plug onto the tail: a sink never plugs
      const double before = node_div(t, -1) + node_div(h, -1);
      const double after = node_div(t, e) + node_div(h, e);
      if (after < before - 1e-12) gains.push_back({before - after, e});
    }
    if (gains.empty()) break;
    std::sort(gains.begin(), gains.end(), [](const auto& x, const auto& y) { return x.first > y.first; });
    bool applied = false;
    for (const auto& [gain, e] : gains) {
      const int t = tail(edges[e], g.forward[e]), h = head(edges[e], g.forward[e]);
      // Flipping t → h into h → t closes a cycle iff t already reaches h another way.
      if (reaches(t, h, e)) continue;
      g.forward[e] = !g.forward[e];
      rebuild_outgoing();
      applied = true;
      break;
    }
    if (!applied) break;
  }
  return g;
}

}  // namespace fabkit::joinery
