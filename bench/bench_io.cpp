// Mesh I/O on bunny00 (37706 vertices, 75408 faces). Budget: read <= 50 ms from binary PLY/STL,
// <= 150 ms from OFF/OBJ. The files are written once per run into a temporary folder, from the
// OFF model, so every reader parses the same mesh. Links fabkit_core_io, benchmark::benchmark.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/io/mesh_io.h"

namespace {

using namespace fabkit;

const Mesh& bunny() {
  static const Mesh mesh = read_mesh(std::string(FABKIT_DATA_DIR) + "/bunny00.off");
  return mesh;
}

// Temporary folder with bunny00 in every format, removed at exit.
class BunnyFiles {
 public:
  BunnyFiles() {
    std::string tmpl = (std::filesystem::temp_directory_path() / "fabkit-bench-io-XXXXXX").string();
    if (!mkdtemp(tmpl.data())) throw std::runtime_error("mkdtemp failed");
    dir_ = tmpl;
  }
  ~BunnyFiles() {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  //! Path of bunny00 as `name` (e.g. "ascii.ply"), written on first use.
  const std::string& path(const std::string& name, bool binary) {
    const std::string p = dir_ + "/" + name;
    for (const std::string& done : written_) {
      if (done == p) return done;
    }
    write_mesh(bunny(), p, {.binary = binary});
    written_.push_back(p);
    return written_.back();
  }
  std::string dir() const { return dir_; }

 private:
  std::string dir_;
  std::vector<std::string> written_;
};

BunnyFiles& files() {
  static BunnyFiles f;
  return f;
}

void set_counters(benchmark::State& state, const std::string& path) {
  state.counters["faces"] = bunny().num_faces();
  state.counters["MB"] = static_cast<double>(std::filesystem::file_size(path)) / 1e6;
}

// `name` is the file name in the temporary folder; its extension picks the format.
void read_bench(benchmark::State& state, const char* name, bool binary) {
  const std::string path = files().path(name, binary);
  for (auto _ : state) {
    Mesh m = read_mesh(path);
    benchmark::DoNotOptimize(m.faces.data());
  }
  set_counters(state, path);
}

void write_bench(benchmark::State& state, const char* name, bool binary) {
  const std::string path = files().dir() + "/w_" + name;
  for (auto _ : state) write_mesh(bunny(), path, {.binary = binary});
  set_counters(state, path);
}

void BM_ReadOffModel(benchmark::State& state) {
  const std::string path = std::string(FABKIT_DATA_DIR) + "/bunny00.off";
  for (auto _ : state) {
    Mesh m = read_mesh(path);
    benchmark::DoNotOptimize(m.faces.data());
  }
  set_counters(state, path);
}
BENCHMARK(BM_ReadOffModel)->Unit(benchmark::kMillisecond);

BENCHMARK_CAPTURE(read_bench, off, "bunny.off", true)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(read_bench, obj, "bunny.obj", true)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(read_bench, ply_binary, "binary.ply", true)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(read_bench, ply_ascii, "ascii.ply", false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(read_bench, stl_binary, "binary.stl", true)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(read_bench, stl_ascii, "ascii.stl", false)->Unit(benchmark::kMillisecond);

BENCHMARK_CAPTURE(write_bench, off, "bunny.off", true)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(write_bench, ply_binary, "binary.ply", true)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(write_bench, stl_binary, "binary.stl", true)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(write_bench, threemf, "bunny.3mf", true)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(write_bench, glb, "bunny.glb", true)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
