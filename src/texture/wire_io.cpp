#include "texture/wire_io.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "core/error.h"

namespace fabkit::texture {

namespace {

constexpr double kCellSlack = 1e-6;  // wire units: how far outside the detected cell a node may lie

std::string shortest(double v) {
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}

std::vector<std::string_view> split_words(std::string_view line) {
  std::vector<std::string_view> words;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    size_t j = i;
    while (j < line.size() && line[j] != ' ' && line[j] != '\t' && line[j] != '\r') ++j;
    if (j > i) words.push_back(line.substr(i, j - i));
    i = j;
  }
  return words;
}

}  // namespace

std::string wire_to_string(const WireNetwork& wire) {
  std::string out = "# fabkit wire network: whole period cell, coordinates in [-0.5, 0.5]^3 (cell width " +
                    shortest(wire.cell_size_mm) + " mm), edges 1-based\n";
  for (const Vec3& p : wire.positions)
    out += "v " + shortest(0.5 * p.x()) + " " + shortest(0.5 * p.y()) + " " + shortest(0.5 * p.z()) + "\n";
  for (const auto& e : wire.edges)
    out += "l " + std::to_string(e[0] + 1) + " " + std::to_string(e[1] + 1) + "\n";
  return out;
}

void write_wire(const std::string& path, const WireNetwork& wire) {
  std::ofstream out(path, std::ios::binary);
  out << wire_to_string(wire);
  if (!out) throw InputError(path + ": cannot write wire file");
}

WireNetwork parse_wire(std::string_view text, const std::string& name) {
  WireNetwork wire;
  std::vector<std::pair<long long, long long>> raw_edges;
  std::vector<int> edge_lines;
  int line_no = 0;
  size_t start = 0;
  while (start <= text.size()) {
    size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view line = text.substr(start, end - start);
    start = end + 1;
    ++line_no;
    const std::vector<std::string_view> w = split_words(line);
    const std::string where = name + ": line " + std::to_string(line_no) + ": ";
    if (w.empty() || w[0][0] == '#' || w[0] == "o" || w[0] == "g") continue;
    if (w[0] == "v") {
      if (w.size() != 4) throw InputError(where + "expected 'v x y z'");
      Vec3 p;
      for (int a = 0; a < 3; ++a) {
        const std::string word(w[a + 1]);
        char* stop = nullptr;
        p[a] = std::strtod(word.c_str(), &stop);
        if (stop != word.c_str() + word.size() || !std::isfinite(p[a]))
          throw InputError(where + "'" + word + "' is not a finite number");
      }
      wire.positions.push_back(p);
    } else if (w[0] == "l") {
      if (w.size() < 3) throw InputError(where + "expected 'l i j' (two or more 1-based node indices)");
      std::vector<long long> ids;
      for (size_t k = 1; k < w.size(); ++k) {
        long long id = 0;
        const auto res = std::from_chars(w[k].data(), w[k].data() + w[k].size(), id);
        if (res.ec != std::errc() || res.ptr != w[k].data() + w[k].size())
          throw InputError(where + "'" + std::string(w[k]) + "' is not a node index");
        if (id < 1)
          throw InputError(where + "node index " + std::to_string(id) + " (indices are 1-based, positive)");
        ids.push_back(id);
      }
      for (size_t k = 0; k + 1 < ids.size(); ++k) {
        if (ids[k] == ids[k + 1])
          throw InputError(where + "edge from node " + std::to_string(ids[k]) + " to itself");
        raw_edges.emplace_back(ids[k], ids[k + 1]);
        edge_lines.push_back(line_no);
      }
    } else {
      throw InputError(where + "unknown directive '" + std::string(w[0]) + "' (expected v or l)");
    }
  }
  if (wire.positions.empty()) throw InputError(name + ": no nodes ('v x y z' lines)");
  if (raw_edges.empty()) throw InputError(name + ": no edges ('l i j' lines)");
  const long long n = static_cast<long long>(wire.positions.size());
  std::set<std::array<int, 2>> seen;
  for (size_t k = 0; k < raw_edges.size(); ++k) {
    auto [a, b] = raw_edges[k];
    if (a > n || b > n)
      throw InputError(name + ": line " + std::to_string(edge_lines[k]) + ": node index " +
                       std::to_string(std::max(a, b)) + " but only " + std::to_string(n) + " nodes");
    std::array<int, 2> e = {static_cast<int>(std::min(a, b) - 1), static_cast<int>(std::max(a, b) - 1)};
    if (seen.insert(e).second) wire.edges.push_back(e);
  }
  // Detect the cell from the bounding box (header comment).
  double lo = wire.positions[0].minCoeff(), hi = wire.positions[0].maxCoeff();
  for (const Vec3& p : wire.positions) {
    lo = std::min(lo, p.minCoeff());
    hi = std::max(hi, p.maxCoeff());
  }
  double scale = 0.0, shift = 0.0;
  if (lo >= -kCellSlack && hi <= 1.0 + kCellSlack) {
    scale = 2.0;  // [0, 1]³
    shift = -0.5;
  } else if (lo >= -0.5 - kCellSlack && hi <= 0.5 + kCellSlack) {
    scale = 2.0;  // [−0.5, 0.5]³
  } else if (lo >= -1.0 - kCellSlack && hi <= 1.0 + kCellSlack) {
    scale = 1.0;  // [−1, 1]³
  } else {
    throw InputError(name + ": node coordinates span [" + shortest(lo) + ", " + shortest(hi) +
                     "], which fits none of the cells [-0.5, 0.5]^3, [0, 1]^3, [-1, 1]^3");
  }
  for (Vec3& p : wire.positions) p = scale * (p + Vec3::Constant(shift));
  wire.thickness_mm.clear();
  return wire;
}

WireNetwork read_wire(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open wire file");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_wire(ss.str(), path);
}

std::vector<BaseEdge> topology_from_wire(const WireNetwork& wire, const std::string& name, double tol) {
  const auto& nodes = base_nodes();
  auto base_node_at = [&](const Vec3& p) {
    for (int i = 0; i < kNumBaseNodes; ++i)
      if ((nodes[i].position - p).cwiseAbs().maxCoeff() <= tol) return i;
    return -1;
  };
  std::set<BaseEdge> found;
  for (size_t k = 0; k < wire.edges.size(); ++k) {
    const Vec3& p = wire.positions[wire.edges[k][0]];
    const Vec3& q = wire.positions[wire.edges[k][1]];
    bool inside = false;
    for (const CubeSymmetry& g : cube_symmetries()) {
      const Vec3 gp = apply_symmetry(g, p), gq = apply_symmetry(g, q);
      if (!in_base_tetrahedron(gp, tol) || !in_base_tetrahedron(gq, tol)) continue;
      inside = true;
      const int a = base_node_at(gp), b = base_node_at(gq);
      if (a < 0 || b < 0 || a == b)
        throw InputError(name + ": edge " + std::to_string(k + 1) +
                         " does not join two default base node positions");
      found.insert({std::min(a, b), std::max(a, b)});
      break;
    }
    if (!inside)
      throw InputError(name + ": edge " + std::to_string(k + 1) + " crosses the symmetry planes of the cell");
  }
  std::vector<BaseEdge> edges(found.begin(), found.end());
  // The file must be exactly the O_h expansion of what was found: same nodes touched, same edges.
  const WireNetwork expanded = expand_pattern(Pattern::from_topology(edges));
  PointIndex index(tol);
  for (const Vec3& p : expanded.positions) index.insert(p);
  std::set<std::array<int, 2>> mine(expanded.edges.begin(), expanded.edges.end()), theirs;
  for (const auto& e : wire.edges) {
    const int a = index.find(wire.positions[e[0]]), b = index.find(wire.positions[e[1]]);
    if (a >= 0 && b >= 0) theirs.insert({std::min(a, b), std::max(a, b)});
  }
  if (theirs != mine || theirs.size() != wire.edges.size())
    throw InputError(name + ": the network is not O_h-symmetric (" + std::to_string(wire.edges.size()) +
                     " edges, its symmetric closure has " + std::to_string(mine.size()) + ")");
  return edges;
}

}  // namespace fabkit::texture
