#include "testing.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <vector>

#include "core/error.h"
#include "core/io/mesh_io.h"

namespace fabkit::testing {

const char* binary_path() { return FABKIT_BUILD_BINARY; }
const char* data_dir() { return FABKIT_BUILD_DATA_DIR; }
const char* test_data_dir() { return FABKIT_BUILD_TEST_DATA_DIR; }
const char* test_tools_dir() { return FABKIT_BUILD_TEST_TOOLS_DIR; }
const char* source_dir() { return FABKIT_BUILD_SOURCE_DIR; }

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

bool in_ci() {
  const char* ci = std::getenv("CI");
  if (!ci || !*ci) return false;
  const std::string v = ci;
  return v != "0" && v != "false";
}

bool have_program(const std::string& name) {
  return std::system(("command -v " + name + " >/dev/null 2>&1").c_str()) == 0;
}

PngColours png_colours(const std::string& png) {
  PngColours out;
  const std::string log = png + ".colours";
  const std::string command = "/usr/bin/python3 " + std::string(FABKIT_TEST_TOOLS_DIR) + "/png_colours.py " + png +
                              " >" + log + " 2>&1";
  const int code = std::system(command.c_str());
  std::ifstream in(log);
  std::string word;
  if (code != 0) {
    std::getline(in, out.error, '\0');
    return out;
  }
  while (in >> word) {
    if (word == "size") {
      in >> out.width >> out.height;
      continue;
    }
    PngColours::Box box;
    in >> box.count >> box.x0 >> box.y0 >> box.x1 >> box.y1;
    if (word == "red") out.red = box;
    if (word == "reddish") out.reddish = box;
    if (word == "bluish") out.bluish = box;
    if (word == "ink") out.ink = box;
  }
  out.ok = out.width > 0;
  return out;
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
