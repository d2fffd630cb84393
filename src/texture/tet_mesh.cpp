#include "texture/tet_mesh.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <unordered_map>
#include <sstream>

#include "core/error.h"
#include "core/io/mesh_io.h"

namespace fabkit::texture {

namespace {

std::string read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open file");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string data = ss.str();
  if (data.empty()) throw InputError(path + ": byte 0: file is empty");
  return data;
}

// A small cursor over text with line tracking, for the ascii formats.
class Cursor {
 public:
  Cursor(const std::string& path, const std::string& data) : path_(path), data_(data) {}

  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(path_ + ": line " + std::to_string(line_) + ": " + what);
  }
  bool at_end() {
    skip_space();
    return pos_ >= data_.size();
  }
  std::string_view token() {
    skip_space();
    const std::size_t start = pos_;
    while (pos_ < data_.size() && !std::isspace(static_cast<unsigned char>(data_[pos_]))) ++pos_;
    return std::string_view(data_).substr(start, pos_ - start);
  }
  template <class T>
  T number(const char* what) {
    const std::string_view t = token();
    if (t.empty()) fail(std::string("unexpected end of file, expected ") + what);
    T v{};
    const auto [p, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
    if (ec != std::errc() || p != t.data() + t.size()) fail(std::string("expected ") + what + ", found '" + std::string(t) + "'");
    if constexpr (std::is_floating_point_v<T>) {
      if (!std::isfinite(v)) fail(std::string(what) + " is not finite");
    }
    return v;
  }
  void skip_line() {
    while (pos_ < data_.size() && data_[pos_] != '\n') ++pos_;
  }
  std::size_t pos() const { return pos_; }
  void set_pos(std::size_t p) {
    for (std::size_t i = pos_; i < p && i < data_.size(); ++i) line_ += data_[i] == '\n';
    pos_ = p;
  }
  const std::string& path() const { return path_; }

 private:
  void skip_space() {
    while (pos_ < data_.size()) {
      const char c = data_[pos_];
      if (c == '#') {  // Medit comments
        skip_line();
        continue;
      }
      if (!std::isspace(static_cast<unsigned char>(c))) break;
      line_ += c == '\n';
      ++pos_;
    }
  }
  const std::string& path_;
  const std::string& data_;
  std::size_t pos_ = 0;
  int line_ = 1;
};

void check_tets(const std::string& path, const TetMesh& m) {
  if (m.tets.empty()) throw InputError(path + ": no tetrahedra in the file");
  for (std::size_t t = 0; t < m.tets.size(); ++t)
    for (int v : m.tets[t])
      if (v < 0 || v >= static_cast<int>(m.nodes.size()))
        throw InputError(path + ": tetrahedron " + std::to_string(t) + " refers to a missing node");
}

TetMesh read_medit(const std::string& path, const std::string& data) {
  Cursor c(path, data);
  TetMesh m;
  while (!c.at_end()) {
    const std::string kw(c.token());
    if (kw == "MeshVersionFormatted" || kw == "Dimension") {
      const int v = c.number<int>("an integer");
      if (kw == "Dimension" && v != 3) c.fail("only 3D meshes are supported");
    } else if (kw == "Vertices") {
      const long n = c.number<long>("a vertex count");
      if (n < 0 || n > static_cast<long>(data.size())) c.fail("implausible vertex count");
      m.nodes.reserve(n);
      for (long i = 0; i < n; ++i) {
        const double x = c.number<double>("x"), y = c.number<double>("y"), z = c.number<double>("z");
        c.number<long>("a reference");
        m.nodes.emplace_back(x, y, z);
      }
    } else if (kw == "Tetrahedra") {
      const long n = c.number<long>("a tetrahedron count");
      if (n < 0 || n > static_cast<long>(data.size())) c.fail("implausible tetrahedron count");
      m.tets.reserve(n);
      for (long i = 0; i < n; ++i) {
        std::array<int, 4> t{};
        for (int& v : t) v = c.number<int>("a vertex index") - 1;
        c.number<long>("a reference");
        m.tets.push_back(t);
      }
    } else if (kw == "End") {
      break;
    } else {
      // Other sections (Triangles, Edges, Corners, ...): "NAME count" followed by rows we skip.
      // Their row width varies, so skip tokens until the next keyword.
      while (!c.at_end()) {
        const std::size_t save = c.pos();
        const std::string_view t = c.token();
        if (!t.empty() && std::isalpha(static_cast<unsigned char>(t[0]))) {
          c.set_pos(save);
          break;
        }
      }
    }
  }
  check_tets(path, m);
  return m;
}

TetMesh read_msh(const std::string& path, const std::string& data) {
  Cursor c(path, data);
  TetMesh m;
  bool binary = false;
  std::map<long, int> node_index;
  auto expect = [&](const char* kw) {
    if (c.token() != kw) c.fail(std::string("expected ") + kw);
  };
  while (!c.at_end()) {
    const std::string kw(c.token());
    if (kw == "$MeshFormat") {
      const double version = c.number<double>("a version");
      if (version < 2.0 || version >= 3.0) c.fail("only Gmsh format 2.x is supported (save as 'Version 2 ASCII/Binary')");
      binary = c.number<int>("a file type") == 1;
      c.number<int>("a data size");
      if (binary) {
        c.skip_line();
        std::size_t p = c.pos() + 1;
        int one = 0;
        if (p + 4 > data.size()) throw InputError(path + ": byte " + std::to_string(p) + ": truncated");
        std::memcpy(&one, data.data() + p, 4);
        if (one != 1) throw InputError(path + ": byte " + std::to_string(p) + ": big-endian binary .msh is not supported");
        c.set_pos(p + 4);
      }
      expect("$EndMeshFormat");
    } else if (kw == "$Nodes") {
      const long n = c.number<long>("a node count");
      if (n < 0 || n > static_cast<long>(data.size())) c.fail("implausible node count");
      m.nodes.reserve(n);
      if (binary) {
        c.skip_line();
        std::size_t p = c.pos() + 1;
        if (p + static_cast<std::size_t>(n) * 28 > data.size())
          throw InputError(path + ": byte " + std::to_string(p) + ": truncated node data");
        for (long i = 0; i < n; ++i, p += 28) {
          int id;
          double xyz[3];
          std::memcpy(&id, data.data() + p, 4);
          std::memcpy(xyz, data.data() + p + 4, 24);
          for (double v : xyz)
            if (!std::isfinite(v)) throw InputError(path + ": byte " + std::to_string(p) + ": coordinate is not finite");
          node_index[id] = static_cast<int>(m.nodes.size());
          m.nodes.emplace_back(xyz[0], xyz[1], xyz[2]);
        }
        c.set_pos(p);
      } else {
        for (long i = 0; i < n; ++i) {
          const long id = c.number<long>("a node id");
          const double x = c.number<double>("x"), y = c.number<double>("y"), z = c.number<double>("z");
          node_index[id] = static_cast<int>(m.nodes.size());
          m.nodes.emplace_back(x, y, z);
        }
      }
      expect("$EndNodes");
    } else if (kw == "$Elements") {
      const long n = c.number<long>("an element count");
      if (n < 0 || n > static_cast<long>(data.size())) c.fail("implausible element count");
      auto node_of = [&](long id, std::size_t where) {
        auto it = node_index.find(id);
        if (it == node_index.end())
          throw InputError(path + ": " + (binary ? "byte " : "element near byte ") + std::to_string(where) +
                           ": element refers to missing node " + std::to_string(id));
        return it->second;
      };
      auto nodes_per = [](int type) {
        switch (type) {
          case 1: return 2; case 2: return 3; case 3: return 4; case 4: return 4; case 5: return 8;
          case 6: return 6; case 7: return 5; case 8: return 3; case 9: return 6; case 10: return 9;
          case 11: return 10; case 15: return 1; default: return -1;
        }
      };
      if (binary) {
        c.skip_line();
        std::size_t p = c.pos() + 1;
        long done = 0;
        while (done < n) {
          if (p + 12 > data.size()) throw InputError(path + ": byte " + std::to_string(p) + ": truncated element data");
          int header[3];
          std::memcpy(header, data.data() + p, 12);
          p += 12;
          const int type = header[0], count = header[1], ntags = header[2];
          const int nn = nodes_per(type);
          if (nn < 0 || count < 0 || ntags < 0)
            throw InputError(path + ": byte " + std::to_string(p) + ": unsupported element type " + std::to_string(type));
          const std::size_t row = 4 * static_cast<std::size_t>(1 + ntags + nn);
          if (p + row * count > data.size()) throw InputError(path + ": byte " + std::to_string(p) + ": truncated element data");
          for (int e = 0; e < count; ++e, p += row) {
            if (type != 4 && type != 11) continue;
            std::array<int, 4> t{};
            for (int k = 0; k < 4; ++k) {
              int id;
              std::memcpy(&id, data.data() + p + 4 * (1 + ntags + k), 4);
              t[k] = node_of(id, p);
            }
            m.tets.push_back(t);
          }
          done += count;
        }
        c.set_pos(p);
      } else {
        for (long i = 0; i < n; ++i) {
          c.number<long>("an element id");
          const int type = c.number<int>("an element type");
          const int ntags = c.number<int>("a tag count");
          for (int k = 0; k < ntags; ++k) c.number<long>("a tag");
          const int nn = nodes_per(type);
          if (nn < 0) c.fail("unsupported element type " + std::to_string(type));
          std::array<int, 4> t{};
          for (int k = 0; k < nn; ++k) {
            const long id = c.number<long>("a node id");
            if (k < 4) t[k] = node_of(id, c.pos());
          }
          if (type == 4 || type == 11) m.tets.push_back(t);
        }
      }
      expect("$EndElements");
    } else if (!kw.empty() && kw[0] == '$') {
      // Unknown section ($PhysicalNames, $Periodic, ...): skip to its end marker.
      const std::string end = "$End" + kw.substr(1);
      while (!c.at_end() && c.token() != end) {
      }
    } else {
      c.fail("unexpected '" + kw + "'");
    }
  }
  check_tets(path, m);
  return m;
}

}  // namespace

TetMesh read_tet_mesh(const std::string& path) {
  const std::string ext = file_extension(path);
  const std::string data = read_all(path);
  if (ext == ".msh") return read_msh(path, data);
  if (ext == ".mesh") return read_medit(path, data);
  throw InputError(path + ": unknown tetrahedral mesh format (expected .msh or .mesh)");
}

void write_msh(const TetMesh& mesh, const std::string& path) {
  std::ofstream out(path);
  if (!out) throw InputError(path + ": cannot write file (folder missing or not writable)");
  out.precision(17);
  out << "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n" << mesh.nodes.size() << "\n";
  for (std::size_t i = 0; i < mesh.nodes.size(); ++i)
    out << i + 1 << " " << mesh.nodes[i].x() << " " << mesh.nodes[i].y() << " " << mesh.nodes[i].z() << "\n";
  out << "$EndNodes\n$Elements\n" << mesh.tets.size() << "\n";
  for (std::size_t t = 0; t < mesh.tets.size(); ++t) {
    out << t + 1 << " 4 2 1 1";
    for (int v : mesh.tets[t]) out << " " << v + 1;
    out << "\n";
  }
  out << "$EndElements\n";
}

TetMesh voxel_tet_mesh(const std::vector<std::uint8_t>& solid, int nx, int ny, int nz, double size,
                       VoxelSplit split) {
  FABKIT_ASSERT(static_cast<long>(solid.size()) == static_cast<long>(nx) * ny * nz, "occupancy size mismatch");
  TetMesh m;
  const double hx = size / nx, hy = size / ny, hz = size / nz;
  // Nodes on the doubled lattice (corners at even, face/voxel centres at odd coordinates).
  std::unordered_map<std::uint64_t, int> id;
  auto node2 = [&](int i, int j, int k) {  // doubled coordinates
    const std::uint64_t key = (std::uint64_t(i) << 42) | (std::uint64_t(j) << 21) | std::uint64_t(k);
    auto [it, inserted] = id.emplace(key, static_cast<int>(m.nodes.size()));
    if (inserted) m.nodes.emplace_back(0.5 * i * hx, 0.5 * j * hy, 0.5 * k * hz);
    return it->second;
  };
  auto node = [&](int i, int j, int k) { return node2(2 * i, 2 * j, 2 * k); };
  if (split == VoxelSplit::kSymmetric24) {
    for (int k = 0; k < nz; ++k)
      for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) {
          if (!solid[(static_cast<std::size_t>(k) * ny + j) * nx + i]) continue;
          const int centre = node2(2 * i + 1, 2 * j + 1, 2 * k + 1);
          for (int axis = 0; axis < 3; ++axis)
            for (int side = 0; side < 2; ++side) {
              // Face centre and the face's 4 corners in cyclic order.
              int fc[3] = {2 * i + 1, 2 * j + 1, 2 * k + 1};
              fc[axis] = 2 * ((axis == 0 ? i : axis == 1 ? j : k) + side);
              const int u = (axis + 1) % 3, v = (axis + 2) % 3;
              const int du[4] = {-1, 1, 1, -1}, dv[4] = {-1, -1, 1, 1};
              int corner[4];
              for (int q = 0; q < 4; ++q) {
                int c[3] = {fc[0], fc[1], fc[2]};
                c[u] += du[q];
                c[v] += dv[q];
                corner[q] = node2(c[0], c[1], c[2]);
              }
              const int face = node2(fc[0], fc[1], fc[2]);
              for (int q = 0; q < 4; ++q) m.tets.push_back({centre, face, corner[q], corner[(q + 1) % 4]});
            }
        }
    return m;
  }
  // The six tets of a cube around its diagonal 000-111: one per order of the three axis steps.
  static const int kOrders[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        if (!solid[(static_cast<std::size_t>(k) * ny + j) * nx + i]) continue;
        for (const auto& order : kOrders) {
          int c[3] = {i, j, k};
          std::array<int, 4> t{};
          t[0] = node(c[0], c[1], c[2]);
          for (int s = 0; s < 3; ++s) {
            ++c[order[s]];
            t[s + 1] = node(c[0], c[1], c[2]);
          }
          m.tets.push_back(t);
        }
      }
  return m;
}

double tet_volume(const TetMesh& mesh, int t) {
  const auto& v = mesh.tets[t];
  const Vec3 a = mesh.nodes[v[1]] - mesh.nodes[v[0]];
  const Vec3 b = mesh.nodes[v[2]] - mesh.nodes[v[0]];
  const Vec3 c = mesh.nodes[v[3]] - mesh.nodes[v[0]];
  return a.dot(b.cross(c)) / 6.0;
}

}  // namespace fabkit::texture
