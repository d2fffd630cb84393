// Not a Google benchmark: the fits of a library's lookup map again (thesis §5.3 step 5), each from
// the sweep point its first attempt started from, with the library's own options, one at a time:
// the "one fit to an isotropic target from a sweep seed" figure of BENCHMARKS.md. Reads
// LIB/library.json (options) and LIB/shards/{coarse,fine,map} (the seeds and the targets).
// Usage: texture_map_fits LIB [N]   (the map's first N targets, default 10)
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "core/error.h"
#include "texture/enumerate.h"
#include "texture/library.h"

using namespace fabkit;
using namespace fabkit::texture;
namespace fs = std::filesystem;

namespace {

Json read(const fs::path& p) {
  std::ifstream in(p);
  if (!in) throw InputError(p.string() + ": cannot open");
  return Json::parse(in);
}

// Shard results of one stage, in task order.
std::vector<Json> stage_results(const fs::path& lib, const std::string& stage) {
  std::map<int, Json> by_task;
  for (const auto& f : fs::directory_iterator(lib / "shards" / stage)) {
    const Json shard = read(f.path());
    for (const Json& r : shard["results"]) by_task[r["task"].get<int>()] = r["result"];
  }
  std::vector<Json> out;
  for (auto& [task, r] : by_task) out.push_back(std::move(r));
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: texture_map_fits LIB [N]\n");
    return 2;
  }
  const fs::path lib = argv[1];
  const int n = argc > 2 ? std::atoi(argv[2]) : 10;
  const Json j = read(lib / "library.json")["options"];
  LibraryOptions o;
  const Json& m = j["material"];
  o.material.youngs_modulus_mpa = m["E"].get<double>();
  o.material.poisson_ratio = m["nu"].get<double>();
  o.material.cell_size_mm = m["cell_size_mm"].get<double>();
  o.material.d_min_mm = m["d_min_mm"].get<double>();
  o.fit_max_iterations = j["fit_max_iterations"].get<int>();
  o.fit_max_resolution = j["fit_max_resolution"].get<int>();
  o.tolerance = j["tolerance"].get<double>();
  o.anisotropy_tolerance = j["anisotropy_tolerance"].get<double>();
  o.resolution = j["resolution"].get<int>();

  std::vector<SweepPoint> points;
  for (const char* stage : {"coarse", "fine"})
    for (const Json& r : stage_results(lib, stage))
      for (const SweepPoint& p : TopologySweep::from_json(r).points) points.push_back(p);
  const Enumeration en = enumerate_topologies();
  const std::vector<Json> map = stage_results(lib, "map");
  std::fprintf(stderr, "%zu sweep points, %zu map targets\n", points.size(), map.size());

  std::printf("| E* (MPa) | ν* | seed topology | s (then) | s (now) | cells evaluated | fine error | A | reached |\n");
  std::printf("|---:|---:|---:|---:|---:|---:|---:|---:|---|\n");
  std::vector<double> seconds;
  for (const Json& t : map) {
    if (static_cast<int>(seconds.size()) >= n) break;
    const Json& a = t["attempts"];
    if (a.empty() || !a[0].contains("seed_E")) continue;
    const auto seed = std::find_if(points.begin(), points.end(), [&](const SweepPoint& p) {
      return p.topology == a[0]["seed_topology"].get<int>() && p.E == a[0]["seed_E"].get<double>() &&
             p.nu == a[0]["seed_nu"].get<double>();
    });
    if (seed == points.end()) continue;
    const double E = t["target"]["E"].get<double>(), nu = t["target"]["nu"].get<double>();
    std::fprintf(stderr, "target E %.4g MPa, nu %.3f from topology %d ...\n", E, nu, seed->topology);
    TwoLevelFitResult r;
    std::string failure;
    try {
      r = fit_from_seed(*seed, E, nu, o, en.topologies);
    } catch (const std::exception& e) {
      failure = e.what();
    }
    const double then = a[0].value("seconds", 0.0);
    if (!failure.empty()) {
      std::printf("| %.4g | %.3f | %d | %.0f | – | – | – | – | no: %s |\n", E, nu, seed->topology, then, failure.c_str());
      continue;
    }
    seconds.push_back(r.seconds);
    std::printf("| %.4g | %.3f | %d | %.0f | %.1f | %d | %.2f %% | %.3f | %s |\n", E, nu, seed->topology, then, r.seconds,
                r.gradient_evaluations + r.fine_evaluations, 100 * r.fine.relative_error, r.fine.anisotropy,
                r.reached ? "yes" : "no");
    std::fflush(stdout);
  }
  std::sort(seconds.begin(), seconds.end());
  if (!seconds.empty()) {
    const size_t k = seconds.size() / 2;
    const double median = seconds.size() % 2 ? seconds[k] : 0.5 * (seconds[k - 1] + seconds[k]);
    std::printf("\nmedian %.1f s over %zu fits\n", median, seconds.size());
  }
  return 0;
}
