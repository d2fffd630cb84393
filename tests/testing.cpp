#include "testing.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <vector>

#include "core/error.h"
#include "core/io/mesh_io.h"

namespace fabkit::testing {

std::string model_path(const std::string& name) {
  return std::string(FABKIT_DATA_DIR) + "/" + name + ".off";
}

Mesh load_model(const std::string& name) {
  const std::string path = model_path(name);
  if (!std::filesystem::exists(path))
    throw InputError(path + ": test model missing; run scripts/setup.sh");
  return read_mesh(path);
}

Mesh load_model_scaled(const std::string& name, double size_mm) {
  Mesh mesh = load_model(name);
  Vec3 lo = mesh.positions[0], hi = lo;
  for (const Vec3& p : mesh.positions) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double scale = size_mm / (hi - lo).maxCoeff();
  for (Vec3& p : mesh.positions) p *= scale;
  return mesh;
}

namespace {
struct TempDirs {
  std::vector<std::filesystem::path> dirs;
  ~TempDirs() {
    std::error_code ec;
    for (const auto& d : dirs) std::filesystem::remove_all(d, ec);
  }
};
TempDirs g_temp_dirs;
}  // namespace

std::string temp_dir() {
  std::string tmpl = (std::filesystem::temp_directory_path() / "fabkit-test-XXXXXX").string();
  char* made = mkdtemp(tmpl.data());
  if (!made) throw std::runtime_error("mkdtemp failed");
  g_temp_dirs.dirs.emplace_back(made);
  return made;
}

}  // namespace fabkit::testing
