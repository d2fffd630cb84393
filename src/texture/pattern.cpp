#include "texture/pattern.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <queue>
#include <set>
#include <sstream>

#include "core/error.h"

namespace fabkit::texture {

namespace {

using Json = nlohmann::ordered_json;

constexpr double kGeometryTolerance = 1e-9;  // cell units

std::string thickness_on_name(ThicknessOn on) { return on == ThicknessOn::kNodes ? "nodes" : "edges"; }

// The barycentric coordinates of a node on its simplex, the implied first one included.
std::vector<double> full_barycentric(int node, const std::vector<double>& offsets) {
  const BaseNode& n = base_nodes()[node];
  std::vector<double> w(n.simplex.size(), 1.0 / static_cast<double>(n.simplex.size()));
  if (offsets.empty()) return w;
  w[0] = 1.0;
  for (size_t k = 0; k < offsets.size(); ++k) {
    w[k + 1] = offsets[k];
    w[0] -= offsets[k];
  }
  return w;
}

std::vector<double> offsets_or_default(int node, const std::vector<double>& offsets) {
  if (!offsets.empty()) return offsets;
  const std::vector<double> w = full_barycentric(node, {});
  return std::vector<double>(w.begin() + 1, w.end());
}

std::string fmt_num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

void check_in(double v, double lo, double hi, const std::string& what) {
  if (!std::isfinite(v) || v < lo - 1e-12 || v > hi + 1e-12)
    throw InputError(what + " = " + fmt_num(v) + " is outside its bounds [" + fmt_num(lo) + ", " +
                     fmt_num(hi) + "]");
}

}  // namespace

double segment_distance(const Vec3& p0, const Vec3& p1, const Vec3& q0, const Vec3& q1) {
  // Closest points of two segments, clamping the parameters (Ericson, Real-Time Collision
  // Detection §5.1.9).
  const Vec3 d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  constexpr double kTiny = 1e-300;
  double s = 0.0, t = 0.0;
  if (a <= kTiny && e <= kTiny) return r.norm();
  if (a <= kTiny) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= kTiny) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2), denom = a * e - b * b;
      s = denom > 1e-15 * a * e ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0.0) {
        t = 0.0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1.0) {
        t = 1.0;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  return ((p0 + s * d1) - (q0 + t * d2)).norm();
}

Pattern Pattern::from_topology(std::vector<BaseEdge> edges, ThicknessOn on, double thickness_mm) {
  for (BaseEdge& e : edges) {
    if (e[0] < 0 || e[1] < 0 || e[0] >= kNumBaseNodes || e[1] >= kNumBaseNodes)
      throw InputError("pattern: base node id outside 0.." + std::to_string(kNumBaseNodes - 1));
    if (e[0] == e[1]) throw InputError("pattern: edge from node " + base_nodes()[e[0]].name + " to itself");
    if (e[0] > e[1]) std::swap(e[0], e[1]);
  }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  Pattern p;
  p.edges = std::move(edges);
  p.thickness_on = on;
  const size_t orbits = on == ThicknessOn::kNodes ? p.node_orbits().size() : p.edges.size();
  p.thickness_mm.assign(orbits, thickness_mm);
  return p;
}

std::vector<int> Pattern::node_orbits() const {
  std::vector<int> used;
  for (const BaseEdge& e : edges) used.insert(used.end(), e.begin(), e.end());
  std::sort(used.begin(), used.end());
  used.erase(std::unique(used.begin(), used.end()), used.end());
  return used;
}

Vec3 Pattern::node_position(int node) const { return base_node_position(node, offsets.at(node)); }

std::vector<double> Pattern::parameters() const {
  std::vector<double> values;
  for (int n : node_orbits())
    for (double o : offsets_or_default(n, offsets[n])) values.push_back(o);
  values.insert(values.end(), thickness_mm.begin(), thickness_mm.end());
  return values;
}

void Pattern::set_parameters(const std::vector<double>& values) {
  const std::vector<int> used = node_orbits();
  size_t needed = thickness_mm.size();
  for (int n : used) needed += base_nodes()[n].dofs();
  if (values.size() != needed)
    throw InputError("pattern: " + std::to_string(values.size()) + " parameters given, " +
                     std::to_string(needed) + " expected");
  size_t k = 0;
  for (int n : used) {
    const int dofs = base_nodes()[n].dofs();
    offsets[n].assign(values.begin() + k, values.begin() + k + dofs);
    k += dofs;
  }
  std::copy(values.begin() + k, values.end(), thickness_mm.begin());
}

std::vector<ParameterInfo> Pattern::parameter_info() const {
  std::vector<ParameterInfo> info;
  const std::vector<int> used = node_orbits();
  for (int n : used)
    for (int k = 0; k < base_nodes()[n].dofs(); ++k)
      info.push_back(
          {base_nodes()[n].name + ".offset" + std::to_string(k), bounds.offset_min, bounds.offset_max});
  for (size_t i = 0; i < thickness_mm.size(); ++i) {
    const std::string orbit =
        thickness_on == ThicknessOn::kNodes ? base_nodes()[used.at(i)].name : base_edge_name(edges.at(i));
    info.push_back({orbit + ".thickness_mm", bounds.thickness_min_mm, bounds.thickness_max_mm});
  }
  return info;
}

void validate_pattern(const Pattern& p, const std::string& what) {
  const PatternBounds& b = p.bounds;
  if (!(b.offset_min >= 0.0 && b.offset_min <= b.offset_max && b.offset_max <= 1.0))
    throw InputError(what + ": offset bounds must satisfy 0 <= min <= max <= 1");
  if (!(b.thickness_min_mm > 0.0 && b.thickness_min_mm <= b.thickness_max_mm &&
        std::isfinite(b.thickness_max_mm)))
    throw InputError(what + ": thickness bounds must satisfy 0 < min <= max");
  if (!(p.cell_size_mm > 0.0 && std::isfinite(p.cell_size_mm)))
    throw InputError(what + ": cell_size_mm must be a positive number");
  if (p.edges.empty()) throw InputError(what + ": a pattern needs at least one edge");
  for (size_t i = 0; i < p.edges.size(); ++i) {
    const BaseEdge& e = p.edges[i];
    if (e[0] < 0 || e[1] >= kNumBaseNodes || e[0] >= e[1])
      throw InputError(what + ": edge " + std::to_string(i) + " must join two different base nodes 0..14");
    if (i > 0 && !(p.edges[i - 1] < e)) throw InputError(what + ": edges must be sorted and unique");
  }
  const std::vector<int> used = p.node_orbits();
  for (int n = 0; n < kNumBaseNodes; ++n) {
    const BaseNode& node = base_nodes()[n];
    if (!p.offsets[n].empty() && static_cast<int>(p.offsets[n].size()) != node.dofs())
      throw InputError(what + ": node " + node.name + " takes " + std::to_string(node.dofs()) +
                       " offsets, got " + std::to_string(p.offsets[n].size()));
    if (node.dofs() == 0 || !std::binary_search(used.begin(), used.end(), n)) continue;
    const std::vector<double> w = full_barycentric(n, p.offsets[n]);
    for (size_t k = 0; k < w.size(); ++k)
      check_in(w[k], b.offset_min, b.offset_max,
               what + ": node " + node.name + " barycentric coordinate " + std::to_string(k));
  }
  const size_t orbits = p.thickness_on == ThicknessOn::kNodes ? used.size() : p.edges.size();
  if (p.thickness_mm.size() != orbits)
    throw InputError(what + ": " + std::to_string(p.thickness_mm.size()) + " thicknesses for " +
                     std::to_string(orbits) + " " + thickness_on_name(p.thickness_on) + " orbits");
  const std::vector<ParameterInfo> info = p.parameter_info();
  const std::vector<double> values = p.parameters();
  for (size_t i = values.size() - orbits; i < values.size(); ++i)
    check_in(values[i], info[i].lower, info[i].upper, what + ": " + info[i].name);
  // §5.3: edges must not cross (no self-intersection) nor lie on top of each other (no coinciding
  // edges), checked at the actual offsets.
  for (size_t i = 0; i < p.edges.size(); ++i)
    for (size_t j = i + 1; j < p.edges.size(); ++j) {
      const BaseEdge &e = p.edges[i], &f = p.edges[j];
      const Vec3 a0 = p.node_position(e[0]), a1 = p.node_position(e[1]);
      const Vec3 b0 = p.node_position(f[0]), b1 = p.node_position(f[1]);
      int shared = -1;
      for (int u : e)
        for (int v : f)
          if (u == v) shared = u;
      const std::string pair = base_edge_name(e) + " and " + base_edge_name(f);
      if (shared < 0) {
        if (segment_distance(a0, a1, b0, b1) <= kGeometryTolerance)
          throw InputError(what + ": edges " + pair + " intersect");
        continue;
      }
      const Vec3 s = p.node_position(shared);
      const Vec3 da = (e[0] == shared ? a1 : a0) - s, db = (f[0] == shared ? b1 : b0) - s;
      if (da.cross(db).norm() <= kGeometryTolerance * da.norm() * db.norm() && da.dot(db) > 0.0)
        throw InputError(what + ": edges " + pair + " overlap");
    }
}

WireNetwork expand_pattern(const Pattern& pattern, const ExpandOptions& options) {
  const std::vector<int> used = pattern.node_orbits();
  std::vector<Vec3> base(kNumBaseNodes);
  for (int n : used) base[n] = pattern.node_position(n);
  WireNetwork wire;
  wire.cell_size_mm = pattern.cell_size_mm;
  wire.thickness_on = pattern.thickness_on;
  PointIndex index(options.merge_tolerance);
  std::set<std::array<int, 2>> seen;
  std::vector<int> id_of(kNumBaseNodes, -1);
  // Fig. 5.9: every image of a base node (edge) under O_h belongs to that node's (edge's) orbit;
  // the base tetrahedron being a fundamental domain, distinct base nodes have distinct orbits.
  for (const CubeSymmetry& g : cube_symmetries()) {
    for (size_t k = 0; k < used.size(); ++k) {
      const int before = index.size();
      id_of[used[k]] = index.insert(apply_symmetry(g, base[used[k]]));
      if (index.size() > before) wire.node_orbit.push_back(static_cast<int>(k));
    }
    for (size_t k = 0; k < pattern.edges.size(); ++k) {
      std::array<int, 2> e = {id_of[pattern.edges[k][0]], id_of[pattern.edges[k][1]]};
      if (e[0] > e[1]) std::swap(e[0], e[1]);
      if (seen.insert(e).second) {
        wire.edges.push_back(e);
        wire.edge_orbit.push_back(static_cast<int>(k));
      }
    }
  }
  wire.positions = index.points();
  const std::vector<int>& orbit =
      pattern.thickness_on == ThicknessOn::kNodes ? wire.node_orbit : wire.edge_orbit;
  if (pattern.thickness_mm.size() ==
      (pattern.thickness_on == ThicknessOn::kNodes ? used.size() : pattern.edges.size()))
    for (int o : orbit) wire.thickness_mm.push_back(pattern.thickness_mm[o]);
  return wire;
}

void compute_orbits(WireNetwork& wire, double tol) {
  wire.node_orbit = point_orbits(wire.positions, true, tol);
  wire.edge_orbit = edge_orbits(wire.positions, wire.edges, true, tol);
}

SupportResult support_test(const WireNetwork& wire, const SupportOptions& options) {
  // Nodes of the tiling: positions wrapped into (−1, 1]³, so a node on a cell face and its copy
  // on the opposite face are one node (§5.3 "considering periodicity").
  const int n = static_cast<int>(wire.positions.size());
  PointIndex tiled(1e-9);
  std::vector<int> cls(n);
  for (int i = 0; i < n; ++i) {
    Vec3 p = wire.positions[i];
    for (int a = 0; a < 3; ++a) p[a] = p[a] - 2.0 * std::ceil((p[a] - 1.0) / 2.0);
    cls[i] = tiled.insert(p);
  }
  const int m = tiled.size();
  std::vector<std::vector<int>> level_neighbours(m);
  std::vector<char> supported(m, 0);
  const double tol = options.level_tolerance;
  for (const auto& e : wire.edges) {
    const double dz = wire.positions[e[1]].z() - wire.positions[e[0]].z();
    const int a = cls[e[0]], b = cls[e[1]];
    // Fig. 5.12: a node strictly above a neighbour has a supporting node.
    if (dz > tol)
      supported[b] = 1;
    else if (dz < -tol)
      supported[a] = 1;
    else {
      level_neighbours[a].push_back(b);
      level_neighbours[b].push_back(a);
    }
  }
  // Fig. 5.12: then breadth-first search spreads support to neighbours at the same level.
  std::queue<int> front;
  for (int c = 0; c < m; ++c)
    if (supported[c]) front.push(c);
  while (!front.empty()) {
    const int c = front.front();
    front.pop();
    for (int d : level_neighbours[c])
      if (!supported[d]) {
        supported[d] = 1;
        front.push(d);
      }
  }
  SupportResult result;
  for (int i = 0; i < n; ++i)
    if (!supported[cls[i]]) result.unsupported_nodes.push_back(i);
  result.printable = result.unsupported_nodes.empty();
  return result;
}

// ---------------------------------------------------------------------------------------------
// JSON pattern files

namespace {

int line_of_byte(std::string_view text, size_t byte) {
  byte = std::min(byte, text.size());
  return 1 +
         static_cast<int>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(byte), '\n'));
}

class Reader {
 public:
  explicit Reader(std::string name) : name_(std::move(name)) {}
  [[noreturn]] void fail(const std::string& pointer, const std::string& what) const {
    throw InputError(name_ + ": " + (pointer.empty() ? "/" : pointer) + ": " + what);
  }
  double number(const Json& j, const std::string& pointer) const {
    if (!j.is_number()) fail(pointer, "expected a number");
    const double v = j.get<double>();
    if (!std::isfinite(v)) fail(pointer, "expected a finite number");
    return v;
  }
  std::array<double, 2> interval(const Json& j, const std::string& pointer) const {
    if (!j.is_array() || j.size() != 2) fail(pointer, "expected [min, max]");
    return {number(j[0], pointer + "/0"), number(j[1], pointer + "/1")};
  }
  int node(const Json& j, const std::string& pointer) const {
    if (j.is_number_integer()) {
      const long long id = j.get<long long>();
      if (id < 0 || id >= kNumBaseNodes) fail(pointer, "unknown node id " + std::to_string(id) + " (0..14)");
      return static_cast<int>(id);
    }
    if (!j.is_string()) fail(pointer, "expected a node name (V0..V3, E0..E5, F0..F3, T0) or id 0..14");
    const int id = find_base_node(j.get<std::string>());
    if (id < 0) fail(pointer, "unknown node '" + j.get<std::string>() + "' (V0..V3, E0..E5, F0..F3, T0)");
    return id;
  }

 private:
  std::string name_;
};

// JSON pointer escaping of one key (RFC 6901).
std::string pointer_key(const std::string& key) {
  std::string out;
  for (char c : key) out += c == '~' ? "~0" : c == '/' ? "~1" : std::string(1, c);
  return out;
}

}  // namespace

Pattern parse_pattern(std::string_view text, const std::string& name) {
  Json doc;
  try {
    doc = Json::parse(text.begin(), text.end());
  } catch (const Json::parse_error& e) {
    std::string reason = e.what();
    const size_t colon = reason.find(": ", reason.find("column"));
    if (colon != std::string::npos) reason = reason.substr(colon + 2);
    throw InputError(name + ": line " + std::to_string(line_of_byte(text, e.byte > 0 ? e.byte - 1 : 0)) +
                     ": malformed JSON: " + reason);
  }
  const Reader r(name);
  if (!doc.is_object()) r.fail("", "expected a JSON object");
  static const std::set<std::string> kKeys = {
      "format",       "version",      "cell_size_mm",         "edges", "offsets",
      "thickness_on", "thickness_mm", "default_thickness_mm", "bounds"};
  for (const auto& [key, value] : doc.items())
    if (!kKeys.count(key)) r.fail("/" + pointer_key(key), "unknown key");
  if (!doc.contains("format") || doc["format"] != "fabkit-pattern")
    r.fail("/format", "expected \"fabkit-pattern\"");
  if (!doc.contains("version") || doc["version"] != 1) r.fail("/version", "expected 1");

  Pattern p;
  if (doc.contains("cell_size_mm")) p.cell_size_mm = r.number(doc["cell_size_mm"], "/cell_size_mm");
  if (!(p.cell_size_mm > 0.0)) r.fail("/cell_size_mm", "must be positive");
  if (doc.contains("bounds")) {
    const Json& b = doc["bounds"];
    if (!b.is_object()) r.fail("/bounds", "expected an object");
    for (const auto& [key, value] : b.items()) {
      if (key == "offset") {
        const auto v = r.interval(value, "/bounds/offset");
        p.bounds.offset_min = v[0];
        p.bounds.offset_max = v[1];
      } else if (key == "thickness_mm") {
        const auto v = r.interval(value, "/bounds/thickness_mm");
        p.bounds.thickness_min_mm = v[0];
        p.bounds.thickness_max_mm = v[1];
      } else {
        r.fail("/bounds/" + pointer_key(key), "unknown key (offset, thickness_mm)");
      }
    }
  }
  if (!doc.contains("edges") || !doc["edges"].is_array() || doc["edges"].empty())
    r.fail("/edges", "expected a non-empty list of [node, node] pairs");
  std::map<BaseEdge, int> edge_index;
  std::vector<BaseEdge> edges;
  for (size_t i = 0; i < doc["edges"].size(); ++i) {
    const Json& e = doc["edges"][i];
    const std::string ptr = "/edges/" + std::to_string(i);
    if (!e.is_array() || e.size() != 2) r.fail(ptr, "expected [node, node]");
    BaseEdge be = {r.node(e[0], ptr + "/0"), r.node(e[1], ptr + "/1")};
    if (be[0] == be[1]) r.fail(ptr, "edge from a node to itself");
    if (be[0] > be[1]) std::swap(be[0], be[1]);
    if (!edge_index.emplace(be, static_cast<int>(i)).second)
      r.fail(ptr, "duplicate edge " + base_edge_name(be));
    edges.push_back(be);
  }
  double default_thickness = 0.5;
  if (doc.contains("default_thickness_mm"))
    default_thickness = r.number(doc["default_thickness_mm"], "/default_thickness_mm");
  ThicknessOn on = ThicknessOn::kNodes;
  if (doc.contains("thickness_on")) {
    const Json& t = doc["thickness_on"];
    if (t == "nodes")
      on = ThicknessOn::kNodes;
    else if (t == "edges")
      on = ThicknessOn::kEdges;
    else
      r.fail("/thickness_on", "expected \"nodes\" or \"edges\"");
  }
  const Pattern topo = Pattern::from_topology(edges, on, default_thickness);
  p.edges = topo.edges;
  p.thickness_on = on;
  p.thickness_mm = topo.thickness_mm;
  const std::vector<int> used = p.node_orbits();
  if (doc.contains("offsets")) {
    const Json& o = doc["offsets"];
    if (!o.is_object()) r.fail("/offsets", "expected an object {node: [coordinates]}");
    for (const auto& [key, value] : o.items()) {
      const std::string ptr = "/offsets/" + pointer_key(key);
      const int n = find_base_node(key);
      if (n < 0) r.fail(ptr, "unknown node '" + key + "'");
      if (!std::binary_search(used.begin(), used.end(), n))
        r.fail(ptr, "node " + key + " is not used by any edge");
      const int dofs = base_nodes()[n].dofs();
      if (!value.is_array() || static_cast<int>(value.size()) != dofs)
        r.fail(ptr, "node " + key + " takes " + std::to_string(dofs) + " offsets");
      for (int k = 0; k < dofs; ++k)
        p.offsets[n].push_back(r.number(value[k], ptr + "/" + std::to_string(k)));
    }
  }
  if (doc.contains("thickness_mm")) {
    const Json& t = doc["thickness_mm"];
    if (!t.is_object()) r.fail("/thickness_mm", "expected an object {orbit: mm}");
    for (const auto& [key, value] : t.items()) {
      const std::string ptr = "/thickness_mm/" + pointer_key(key);
      int slot = -1;
      if (on == ThicknessOn::kNodes) {
        const int n = find_base_node(key);
        if (n < 0) r.fail(ptr, "unknown node '" + key + "'");
        const auto it = std::lower_bound(used.begin(), used.end(), n);
        if (it == used.end() || *it != n) r.fail(ptr, "node " + key + " is not used by any edge");
        slot = static_cast<int>(it - used.begin());
      } else {
        const size_t dash = key.find('-');
        const int a = dash == std::string::npos ? -1 : find_base_node(key.substr(0, dash));
        const int b = dash == std::string::npos ? -1 : find_base_node(key.substr(dash + 1));
        if (a < 0 || b < 0) r.fail(ptr, "expected an edge name like \"V0-E3\"");
        const BaseEdge be = {std::min(a, b), std::max(a, b)};
        const auto it = std::lower_bound(p.edges.begin(), p.edges.end(), be);
        if (it == p.edges.end() || *it != be) r.fail(ptr, "edge " + key + " is not in \"edges\"");
        slot = static_cast<int>(it - p.edges.begin());
      }
      p.thickness_mm[slot] = r.number(value, ptr);
    }
  }
  validate_pattern(p, name);
  return p;
}

Pattern read_pattern(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open pattern file");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_pattern(ss.str(), path);
}

std::string pattern_to_json(const Pattern& p) {
  Json doc;
  doc["format"] = "fabkit-pattern";
  doc["version"] = 1;
  doc["cell_size_mm"] = p.cell_size_mm;
  Json edges = Json::array();
  for (const BaseEdge& e : p.edges) edges.push_back({base_nodes()[e[0]].name, base_nodes()[e[1]].name});
  doc["edges"] = edges;
  Json offsets = Json::object();
  const std::vector<int> used = p.node_orbits();
  for (int n : used)
    if (base_nodes()[n].dofs() > 0) offsets[base_nodes()[n].name] = offsets_or_default(n, p.offsets[n]);
  doc["offsets"] = offsets;
  doc["thickness_on"] = thickness_on_name(p.thickness_on);
  Json thickness = Json::object();
  for (size_t i = 0; i < p.thickness_mm.size(); ++i)
    thickness[p.thickness_on == ThicknessOn::kNodes ? base_nodes()[used.at(i)].name
                                                    : base_edge_name(p.edges.at(i))] = p.thickness_mm[i];
  doc["thickness_mm"] = thickness;
  doc["bounds"] = {{"offset", {p.bounds.offset_min, p.bounds.offset_max}},
                   {"thickness_mm", {p.bounds.thickness_min_mm, p.bounds.thickness_max_mm}}};
  return doc.dump(2) + "\n";
}

void write_pattern(const std::string& path, const Pattern& pattern) {
  std::ofstream out(path, std::ios::binary);
  out << pattern_to_json(pattern);
  if (!out) throw InputError(path + ": cannot write pattern file");
}

}  // namespace fabkit::texture
