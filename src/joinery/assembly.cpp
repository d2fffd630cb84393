#include "joinery/assembly.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "core/union_find.h"
#include "joinery/slice_graph.h"

namespace fabkit::joinery {

namespace {

// The piece's material with the slits of the given joints cut (those whose orientation is known).
Polygons2 material(const Structure& s, int piece, const std::vector<char>& known, double thickness_mm) {
  Polygons2 slits;
  for (size_t k = 0; k < s.joints.size(); ++k) {
    const Joint& j = s.joints[k];
    if (!known[k] || (j.a != piece && j.b != piece)) continue;
    slits.push_back(slit_rectangle(s.slices[piece], j, thickness_mm));
  }
  return slits.empty() ? s.slices[piece].region : polygon_difference(s.slices[piece].region, slits);
}

// The final straight slide of piece p along its insertion: long enough for every slit to clear
// the plate it holds (its length along the joint line, from the middle out through p's edge,
// measured along the insertion), plus 2τ.
double slide_length(const Structure& s, int p, const std::vector<int>& out, double thickness_mm) {
  const Slice& slice = s.slices[p];
  if (slice.insertion.isZero()) return 0.0;
  const Vec3 d = slice.insertion.normalized();
  double travel = 0.0;
  for (int e : out) {
    const Joint& j = s.joints[e];
    const Vec2 m = slice.plane.to_2d(j.middle());
    const Vec2 dir = Vec2(j.direction.dot(slice.plane.u), j.direction.dot(slice.plane.v)).normalized();
    double t_end = 0.5 * j.length();
    for (const auto& iv : line_intervals(slice.region, m, dir))
      if (iv[0] <= 1e-9 && iv[1] >= 0) t_end = std::max(t_end, iv[1]);
    const double c = std::max(0.2, j.direction.normalized().dot(d));
    travel = std::max(travel, t_end / c);
  }
  return travel + 2.0 * thickness_mm;
}

}  // namespace

InsertionPlan plan_insertions(Structure& s, const std::vector<int>& order, double thickness_mm, bool choose) {
  InsertionPlan plan;
  const int n = static_cast<int>(s.slices.size());
  std::vector<char> known(s.joints.size(), 0);  // orientation fixed (its tail is placed)
  std::vector<char> placed(n, 0);
  std::vector<int> standing;
  for (int k = 0; k < static_cast<int>(order.size()); ++k) {
    const int p = order[k];
    std::vector<int> out;
    for (int e = 0; e < static_cast<int>(s.joints.size()); ++e)
      if (s.joints[e].a == p) out.push_back(e);
    // Candidate directions: the joints' directions by eq. 3.2's inner max (least divergent first),
    // each in both senses (the slits open towards the surface or inwards).
    std::vector<Vec3> candidates;
    if (!choose || out.empty()) {
      candidates.push_back(s.slices[p].insertion);
    } else {
      std::vector<std::pair<double, int>> rank;
      for (int e : out) {
        double worst = 0.0;
        for (int f : out) worst = std::max(worst, line_angle(s.joints[e].direction, s.joints[f].direction));
        rank.push_back({worst, e});
      }
      std::stable_sort(rank.begin(), rank.end());
      // The three least divergent joint lines, both senses; then slides turned within the plane
      // by up to 30° from the best two (the slits widen by the sweep, Fig. 3.6): a ribbon that
      // curves back across its joint line may pass that way. At most 14 sweeps per piece.
      if (rank.size() > 3) rank.resize(3);
      for (const auto& [w, e] : rank)
        for (double sign : {1.0, -1.0}) candidates.push_back(sign * s.joints[e].direction.normalized());
      const Vec3 n = s.slices[p].plane.normal().normalized();
      const size_t straight = 2;
      for (double deg : {15.0, -15.0, 30.0, -30.0})
        for (size_t c = 0; c < straight; ++c) {
          const double t = deg * std::numbers::pi / 180.0;
          candidates.push_back(std::cos(t) * candidates[c] + std::sin(t) * n.cross(candidates[c]));
        }
    }
    const std::vector<Joint> original = s.joints;
    // p slides along d: its joints point along d (their slits in p open ahead of it).
    const auto orient = [&](const Vec3& d) {
      for (int e : out) {
        Joint& j = s.joints[e];
        j = original[e];
        if (j.direction.dot(d) < 0) {
          j.direction = -j.direction;
          std::swap(j.start, j.end);
        }
      }
      s.slices[p].insertion = d;
      s.slices[p].travel_mm = slide_length(s, p, out, thickness_mm);
    };
    if (!choose) s.slices[p].travel_mm = slide_length(s, p, out, thickness_mm);
    bool ok = false;
    std::vector<Collision> first_hits;
    const auto joined_to_p = [&](int q) {
      for (const Joint& j : s.joints)
        if ((j.a == p && j.b == q) || (j.b == p && j.a == q)) return true;
      return false;
    };
    Vec3 first_choice = Vec3::Zero();
    // The directions that left the piece (and those it plugs onto) whole but collided, with their hits.
    std::vector<std::pair<Vec3, std::vector<Collision>>> tried;
    for (size_t c = 0; c < candidates.size() && !ok; ++c) {
      const Vec3 d = candidates[c];
      if (choose) {
        orient(d);
      }
      for (int e : out) known[e] = 1;
      MovingPiece moving{s.slices[p].plane, material(s, p, known, thickness_mm), s.slices[p].insertion};
      moving.travel_mm = s.slices[p].travel_mm;
      std::vector<MovingPiece> others;
      std::vector<int> ids;
      for (int q : standing) {
        others.push_back({s.slices[q].plane, material(s, q, known, thickness_mm), Vec3::Zero()});
        ids.push_back(q);
      }
      const std::vector<StepCollision> hits = sweep_collisions(moving, others, thickness_mm);
      if (c == 0) {
        first_choice = d;
        for (const StepCollision& h : hits) first_hits.push_back({k, p, ids[h.other], h.overlap_mm2});
      }
      // A slit that cuts the piece apart (a sweep sideways), or cuts apart a piece it plugs onto
      // (whose slit side this direction decides), is no better than a collision.
      bool whole = region_pieces(moving.material).size() == 1;
      for (int e : out) whole = whole && region_pieces(material(s, s.joints[e].b, known, thickness_mm)).size() == 1;
      ok = hits.empty() && whole;
      if (!hits.empty() && whole) {
        tried.push_back({d, {}});
        for (const StepCollision& h : hits) tried.back().second.push_back({k, p, ids[h.other], h.overlap_mm2});
      }
      if (ok && c > 0) ++plan.reoriented;
    }
    // Fix by cutting a clearance (beyond the thesis' Fig. 3.6 widening): along a slide that
    // collided (least divergent first), cut out of the piece everything the standing plates it
    // hits sweep through; kept if the piece stays one part, keeps every joint and then slides
    // free. (Along a slide that hits the piece's own mate, the clearance takes the joint.)
    const Polygons2 before = s.slices[p].region;
    for (size_t t = 0; t < tried.size() && !ok && choose; ++t) {
      const Vec3 d = tried[t].first;
      orient(d);
      MovingPiece moving{s.slices[p].plane, material(s, p, known, thickness_mm), d};
      moving.travel_mm = s.slices[p].travel_mm;
      Polygons2 clearance;
      for (const Collision& c : tried[t].second) {
        const MovingPiece other{s.slices[c.other].plane, material(s, c.other, known, thickness_mm), Vec3::Zero()};
        for (Polygon2& ring : swept_footprint(moving, other, thickness_mm)) clearance.push_back(std::move(ring));
      }
      if (clearance.empty()) continue;
      s.slices[p].region = polygon_difference(before, offset_polygons(polygon_union(clearance, {}), 0.1));
      bool keeps = region_pieces(s.slices[p].region).size() == 1;
      for (const Joint& j : s.joints)
        if (j.a == p || j.b == p) keeps = keeps && region_contains(s.slices[p].region, s.slices[p].plane.to_2d(j.middle()));
      moving.material = material(s, p, known, thickness_mm);
      if (keeps && region_pieces(moving.material).size() == 1) {
        std::vector<MovingPiece> others;
        for (int q : standing) others.push_back({s.slices[q].plane, material(s, q, known, thickness_mm), Vec3::Zero()});
        ok = sweep_collisions(moving, others, thickness_mm).empty();
      }
      if (ok) {
        ++plan.clearance_cuts;
        if (t > 0) ++plan.reoriented;
      } else {
        s.slices[p].region = before;
      }
    }
    if (!ok) {
      // Keep the least divergent choice and report it.
      ++plan.blocked;
      plan.blocked_pieces.push_back({k, p, tried.empty()});
      if (choose) {
        orient(first_choice);
      }
      plan.collisions.insert(plan.collisions.end(), first_hits.begin(), first_hits.end());
      // Escapes: the directions that only hit pieces it is not joined to.
      for (auto& [d, hits] : tried)
        if (std::none_of(hits.begin(), hits.end(), [&](const Collision& c) { return joined_to_p(c.other); }))
          plan.escapes.push_back(std::move(hits));
    }
    placed[p] = 1;
    standing.push_back(p);
  }
  return plan;
}

InsertionPlan plan_insertions_reordering(Structure& structure, std::vector<int>& order, double thickness_mm,
                                         int max_trials) {
  const Structure original = structure;
  InsertionPlan plan = plan_insertions(structure, order, thickness_mm, true);
  std::vector<std::vector<int>> heads(structure.slices.size()), tails(structure.slices.size());
  for (const Joint& j : original.joints) {
    heads[j.a].push_back(j.b);
    tails[j.b].push_back(j.a);
  }
  int trials = 0, moved = 0;
  bool improved = true;
  while (improved && plan.blocked > 0 && trials < max_trials) {
    improved = false;
    // Candidate moves for each escape (a direction of a blocked piece that only hits pieces it
    // is not joined to), when the blocked piece does not depend on them (no chain of plugging
    // leads from it to one of them): either the blocked piece, with whatever it depends on that
    // comes after the earliest of them, moves (in order) to just before that one; or they, with
    // whatever depends on them and comes before the blocked piece, move (in order) to just after
    // it. Both orders keep every piece after the pieces it plugs onto. Escapes with fewer, smaller
    // hits first; duplicate orders once.
    const auto pos = [&](int v) { return static_cast<int>(std::find(order.begin(), order.end(), v) - order.begin()); };
    // Marks v and everything reachable from it through `next` (heads: what v depends on; tails:
    // what depends on v) among the positions [lo, hi].
    const auto closure = [&](const std::vector<std::vector<int>>& next, const std::vector<int>& from, int lo, int hi) {
      std::vector<char> in(order.size(), 0);
      std::vector<int> stack;
      for (int v : from)
        if (!in[v]) in[v] = 1, stack.push_back(v);
      while (!stack.empty()) {
        const int v = stack.back();
        stack.pop_back();
        for (int w : next[v]) {
          const int at = pos(w);
          if (!in[w] && at >= lo && at <= hi) in[w] = 1, stack.push_back(w);
        }
      }
      return in;
    };
    // The order with the marked pieces taken out and put back, in order, before position `at`
    // of the original order (or after it, with `after`).
    const auto moved_order = [&](const std::vector<char>& marked, int at, bool after) {
      std::vector<int> m, block;
      for (int v : order)
        if (marked[v]) block.push_back(v);
      for (int k = 0; k < static_cast<int>(order.size()); ++k) {
        if (k == at && !after) m.insert(m.end(), block.begin(), block.end());
        if (!marked[order[k]]) m.push_back(order[k]);
        if (k == at && after) m.insert(m.end(), block.begin(), block.end());
      }
      return m;
    };
    std::vector<std::vector<Collision>> escapes = plan.escapes;
    const auto cost = [](const std::vector<Collision>& e) {
      double a = 0.0;
      for (const Collision& c : e) a += c.overlap_mm2;
      return std::make_pair(e.size(), a);
    };
    std::stable_sort(escapes.begin(), escapes.end(), [&](const auto& x, const auto& y) { return cost(x) < cost(y); });
    std::vector<std::vector<int>> moves;
    const auto add = [&moves](std::vector<int> m) {
      if (std::find(moves.begin(), moves.end(), m) == moves.end()) moves.push_back(std::move(m));
    };
    for (const std::vector<Collision>& e : escapes) {
      const int piece = e.front().piece, at_piece = pos(piece);
      int first = at_piece;
      std::vector<int> others;
      for (const Collision& c : e) {
        first = std::min(first, pos(c.other));
        others.push_back(c.other);
      }
      const std::vector<char> needs = closure(heads, {piece}, first, at_piece);     // piece and what it needs
      const std::vector<char> needing = closure(tails, others, first, at_piece);  // they and what needs them
      bool independent = true;
      for (size_t v = 0; v < order.size(); ++v) independent = independent && !(needs[v] && needing[v]);
      if (!independent) continue;
      add(moved_order(needs, first, false));
      add(moved_order(needing, at_piece, true));
    }
    for (const std::vector<int>& candidate : moves) {
      if (trials++ >= max_trials) break;
      Structure trial = original;
      InsertionPlan p = plan_insertions(trial, candidate, thickness_mm, true);
      if (p.blocked >= plan.blocked) continue;
      plan = p;
      plan.reordered = ++moved;
      order = candidate;
      structure = std::move(trial);
      improved = true;
      break;
    }
  }
  plan.reordered = moved;
  return plan;
}

namespace {

int components(const Structure& s) {
  const int n = static_cast<int>(s.slices.size());
  UnionFind groups(n);
  for (const Joint& j : s.joints) groups.unite(j.a, j.b);
  int count = 0;
  for (int i = 0; i < n; ++i) count += groups.find(i) == i;
  return count;
}

// split_cut_apart_pieces for the pieces with split[i] set (their parts in parts[i]).
Structure split_pieces(const Structure& s, const std::vector<Polygons2>& cut, const std::vector<char>& split,
                       double min_area_mm2, std::vector<int>& order, int* dropped) {
  const int n = static_cast<int>(s.slices.size());
  Structure next;
  std::vector<std::vector<int>> now(n);
  for (int i = 0; i < n; ++i) {
    if (!split[i]) {
      now[i].push_back(static_cast<int>(next.slices.size()));
      next.slices.push_back(s.slices[i]);
      continue;
    }
    for (Polygons2& part : region_pieces(cut[i])) {
      if (std::abs(signed_area(part)) < min_area_mm2) {
        ++*dropped;
        continue;
      }
      Slice piece = s.slices[i];
      piece.source = piece.source >= 0 ? piece.source : piece.id;
      piece.region = std::move(part);
      now[i].push_back(static_cast<int>(next.slices.size()));
      next.slices.push_back(std::move(piece));
    }
  }
  // The part of piece i keeping material beside the joint: a's slit runs from the middle towards
  // +direction, b's towards −direction, so a keeps the line just before the middle, b just after.
  const auto holder = [&](int i, const Joint& j, double side) {
    if (!split[i]) return now[i][0];
    const double eps = std::min(0.5, 0.25 * j.length());
    const Vec3 x = j.middle() + side * eps * j.direction.normalized();
    for (int q : now[i])
      if (region_contains(next.slices[q].region, next.slices[q].plane.to_2d(x))) return q;
    return -1;
  };
  std::vector<int> joints_of(next.slices.size(), 0);
  std::vector<Joint> joints;
  for (const Joint& j : s.joints) {
    const int a = holder(j.a, j, -1.0), b = holder(j.b, j, 1.0);
    if (a < 0 || b < 0) continue;
    Joint k = j;
    k.a = a;
    k.b = b;
    joints.push_back(k);
    ++joints_of[a];
    ++joints_of[b];
  }
  // Drop the parts without a joint; renumber.
  std::vector<int> id(next.slices.size(), -1);
  Structure out;
  for (size_t q = 0; q < next.slices.size(); ++q) {
    if (joints_of[q] == 0) {
      ++*dropped;
      continue;
    }
    id[q] = static_cast<int>(out.slices.size());
    out.slices.push_back(next.slices[q]);
    out.slices.back().id = id[q];
  }
  for (Joint& j : joints) {
    j.a = id[j.a];
    j.b = id[j.b];
    out.joints.push_back(j);
  }
  std::vector<int> new_order;
  for (int v : order)
    for (int q : now[v])
      if (id[q] >= 0) new_order.push_back(id[q]);
  order = std::move(new_order);
  return out;
}

}  // namespace

CutApartSplit split_cut_apart_pieces(Structure& s, std::vector<int>& order, double thickness_mm, double min_area_mm2) {
  CutApartSplit result;
  const std::vector<Polygons2> cut = slit_regions(s, thickness_mm);
  const int n = static_cast<int>(s.slices.size());
  const int before = components(s);
  // Greedily, piece by piece: a split is kept unless it cuts the structure into more groups
  // (a piece that bridges two groups through different parts stays as it is).
  std::vector<char> split(n, 0);
  for (int i = 0; i < n; ++i) {
    if (region_pieces(cut[i]).size() <= 1) continue;
    split[i] = 1;
    std::vector<int> o = order;
    int dropped = 0;
    if (components(split_pieces(s, cut, split, min_area_mm2, o, &dropped)) > before) split[i] = 0;
  }
  for (char c : split) result.split += c;
  if (result.split == 0) return result;
  s = split_pieces(s, cut, split, min_area_mm2, order, &result.dropped);
  return result;
}

SlitMargin slit_margin(const Structure& s, const std::vector<Polygons2>& regions, double thickness_mm) {
  SlitMargin m;
  m.min_margin_mm = std::numeric_limits<double>::infinity();
  for (const Joint& j : s.joints)
    for (int piece : {j.a, j.b}) {
      const Slice& slice = s.slices[piece];
      const double sign = piece == j.a ? 1.0 : -1.0;
      const Vec2 dir = sign * Vec2(j.direction.dot(slice.plane.u), j.direction.dot(slice.plane.v)).normalized();
      const Vec2 side(-dir.y(), dir.x());
      const Vec2 mid = slice.plane.to_2d(j.middle());
      const double need = std::max(slit_width(j.angle_rad, thickness_mm), plate_crossing_width(j.angle_rad, thickness_mm));
      bool wide = false;
      ++m.slits;
      for (double f : {0.25, 0.5, 0.75}) {
        const Vec2 q = mid + f * 0.5 * j.length() * dir;
        double lo = -std::numeric_limits<double>::infinity(), hi = std::numeric_limits<double>::infinity();
        bool inside = false;
        for (const auto& iv : line_intervals(regions[piece], q, side)) {
          if (iv[0] < 0 && iv[1] > 0) inside = true;
          if (iv[1] <= 0) lo = std::max(lo, iv[1]);
          if (iv[0] >= 0) hi = std::min(hi, iv[0]);
        }
        // The gap must hold the plate centred on the joint line: twice the nearer side.
        const double width = inside ? 0.0 : 2.0 * std::min(-lo, hi);
        if (!std::isfinite(width)) continue;  // open on a side: nothing to measure
        m.min_margin_mm = std::min(m.min_margin_mm, width - need);
        wide = wide || width > need + 0.01;
      }
      m.widened += wide;
    }
  if (!std::isfinite(m.min_margin_mm)) m.min_margin_mm = 0.0;
  return m;
}

}  // namespace fabkit::joinery
