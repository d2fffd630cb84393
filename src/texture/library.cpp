#include "texture/library.h"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include "core/error.h"
#include "core/io/text_output.h"
#include "texture/cell_mesh.h"
#include "texture/homogenize_pipeline.h"
#include "texture/enumerate.h"
#include "texture/fit.h"
#include "texture/fit_two_level.h"
#include "texture/library_svg.h"
#include "texture/pattern_gradient.h"

namespace fabkit::texture {

namespace fs = std::filesystem;

namespace {

bool isotropic(const SweepPoint& p, const LibraryOptions& o) {
  return p.anisotropy > o.isotropy_min && p.anisotropy < o.isotropy_max && p.E > 0;
}

EnuPoint enu(double e, double nu) { return {std::log10(e), nu}; }

Json pattern_object(const Pattern& p) { return Json::parse(pattern_to_json(p)); }

// The fit's options for the library's base material, cell size and d_min.
FitOptions fit_options(const SweepMaterial& m) {
  FitOptions f;
  f.youngs_modulus_mpa = m.youngs_modulus_mpa;
  f.poisson_ratio = m.poisson_ratio;
  f.cell_size_mm = m.cell_size_mm;
  f.d_min_mm = m.d_min_mm;
  return f;
}

}  // namespace

TwoLevelFitResult fit_from_seed(const SweepPoint& seed, double E, double nu, const LibraryOptions& o,
                                const std::vector<EnumeratedTopology>& topologies) {
  Pattern start = topology_pattern(topologies.at(seed.topology - 1), o.material);
  start.set_parameters(seed.parameters);
  TwoLevelFitOptions f;
  f.fit = fit_options(o.material);
  f.fit.max_iterations = o.fit_max_iterations;
  f.fit.tolerance = o.tolerance;
  f.coarse_resolution = o.fit_max_resolution;
  f.fine_resolution = o.resolution;
  f.anisotropy_tolerance = o.anisotropy_tolerance;
  return fit_two_level(start, FitTarget::isotropic(E, nu), f);
}

namespace {

// What the fits of one target of the map found.
struct TargetFit {
  double E = 0, nu = 0;
  bool ok = false;
  LibraryEntry entry;
  double seconds = 0;
  int gradient_evaluations = 0;
  Json attempts = Json::array();
  Json to_json() const {
    Json j = {{"target", {{"E", E}, {"nu", nu}}}, {"ok", ok}, {"seconds", seconds},
              {"gradient_evaluations", gradient_evaluations}, {"attempts", attempts}};
    if (ok) j["entry"] = entry.to_json();
    return j;
  }
};

// Step 5 for one target: fits from the nearest seeds until one gives an entry. The fits run on
// meshes of at most fit_max_resolution and are checked (and corrected) at the entry resolution,
// by default the pattern's automatic one, what `texture homogenize` uses (fit_two_level.h).
TargetFit fit_target(double E, double nu, const std::vector<SweepPoint>& seeds, const LibraryOptions& o,
                     const std::vector<EnumeratedTopology>& topologies) {
  const auto t0 = std::chrono::steady_clock::now();
  TargetFit out;
  out.E = E;
  out.nu = nu;
  for (const SweepPoint& seed : seeds) {
    Json attempt = {{"seed_topology", seed.topology}, {"seed_E", seed.E}, {"seed_nu", seed.nu}};
    try {
      const TwoLevelFitResult fit = fit_from_seed(seed, E, nu, o, topologies);
      out.gradient_evaluations += fit.gradient_evaluations + fit.fine_evaluations;
      attempt["relative_error"] = fit.fine.relative_error;
      attempt["anisotropy"] = fit.fine.anisotropy;
      attempt["corrections"] = fit.corrections;
      attempt["seconds"] = fit.seconds;
      if (fit.reached) {
        out.ok = true;
        LibraryEntry& e = out.entry;
        e.topology = seed.topology;
        e.pattern = fit.pattern;
        e.target_E = E;
        e.target_nu = nu;
        e.E = fit.fine.E;
        e.nu = fit.fine.nu;
        e.G = fit.fine.G;
        e.anisotropy = fit.fine.anisotropy;
        e.relative_error = fit.fine.relative_error;
        e.resolution = fit.fine_resolution;
      }
    } catch (const InputError& e) {
      attempt["error"] = e.what();
    } catch (const InfeasibleError& e) {
      attempt["error"] = e.what();
    }
    out.attempts.push_back(attempt);
    if (out.ok) break;
  }
  out.seconds = seconds_since(t0);
  return out;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

void LibraryOptions::validate() const {
  auto check_grid = [](const SweepGrid& g, const std::string& name) {
    if (g.offsets.empty() || g.thicknesses_mm.empty()) throw InputError(name + ": empty grid");
    for (double v : g.offsets)
      if (!(v > 0 && v < 1)) throw InputError(name + ": offsets must lie in (0, 1)");
    for (double v : g.thicknesses_mm)
      if (!(v > 0)) throw InputError(name + ": thicknesses must be > 0");
    if (g.variants < 1) throw InputError(name + ": --variants must be >= 1");
    if (g.resolution < 8 || g.resolution % 2) throw InputError(name + ": the resolution must be even and >= 8");
  };
  check_grid(coarse, "coarse sweep");
  check_grid(fine, "fine sweep");
  if (extreme_variants < 0) throw InputError("--extreme-variants must be >= 0");
  if (extreme_variants > 0) {
    if (thick_mm.empty()) throw InputError("the thick-bar sweep needs at least one thickness");
    for (double v : thick_mm)
      if (!(v >= material.d_min_mm)) throw InputError("the thick-bar sweep's thicknesses must be >= --d-min");
  }
  if (!(material.youngs_modulus_mpa > 0)) throw InputError("--base-E must be > 0");
  if (!(material.poisson_ratio > -1 && material.poisson_ratio < 0.5)) throw InputError("--base-nu must lie in (-1, 0.5)");
  if (!(material.cell_size_mm > 0)) throw InputError("--cell-size must be > 0");
  if (!(material.d_min_mm > 0)) throw InputError("--d-min must be > 0");
  if (!(isotropy_min < 1 && isotropy_max > 1)) throw InputError("the isotropy band must contain 1");
  if (max_topologies < 1) throw InputError("--max-topologies must be >= 1");
  if (!(cover_fraction > 0 && cover_fraction <= 1)) throw InputError("--cover-fraction must lie in (0, 1]");
  if (grid_log_e < 2 || grid_nu < 2) throw InputError("--grid must be at least 2x2");
  if (seeds_per_target < 1) throw InputError("--seeds must be >= 1");
  if (frontier_rounds < 0) throw InputError("--frontier-rounds must be >= 0");
  if (fit_max_iterations < 1) throw InputError("--max-iterations must be >= 1");
  if (fit_max_resolution < 8) throw InputError("--fit-resolution must be >= 8");
  if (shards < 1) throw InputError("--shards must be >= 1");
  if (threads < 0) throw InputError("--threads must be >= 0");
}

Json LibraryOptions::to_json() const {
  Json j = {{"material", material.to_json()},
            {"topologies", topologies},
            {"coarse", coarse.to_json()},
            {"fine", fine.to_json()},
            {"isotropy", {isotropy_min, isotropy_max}},
            {"family", family},
            {"max_topologies", max_topologies},
            {"cover_fraction", cover_fraction},
            {"grid", {grid_log_e, grid_nu}},
            {"seeds_per_target", seeds_per_target},
            {"fit_max_iterations", fit_max_iterations},
            {"fit_max_resolution", fit_max_resolution},
            {"tolerance", tolerance},
            {"anisotropy_tolerance", anisotropy_tolerance},
            {"resolution", resolution}};
  // Absent when off, so a library built before these sweeps existed keeps its fingerprints.
  if (extreme_variants > 0) j["extremes"] = {{"variants", extreme_variants}, {"thick_mm", thick_mm}};
  return j;
}

Json LibraryEntry::to_json() const {
  return {{"topology", topology}, {"target", {{"E", target_E}, {"nu", target_nu}}},
          {"E", E},               {"nu", nu},
          {"G", G},               {"anisotropy", anisotropy},
          {"relative_error", relative_error}, {"resolution", resolution},
          {"pattern", pattern_object(pattern)}};
}

LibraryEntry LibraryEntry::from_json(const Json& j, const std::string& what) {
  LibraryEntry e;
  e.topology = j.at("topology").get<int>();
  e.target_E = j.at("target").at("E").get<double>();
  e.target_nu = j.at("target").at("nu").get<double>();
  e.E = j.at("E").get<double>();
  e.nu = j.at("nu").get<double>();
  e.G = j.at("G").get<double>();
  e.anisotropy = j.at("anisotropy").get<double>();
  e.relative_error = j.at("relative_error").get<double>();
  e.resolution = j.at("resolution").get<int>();
  e.pattern = parse_pattern(j.at("pattern").dump(), what);
  return e;
}

Json FamilyCoverage::to_json() const {
  return {{"family", family},         {"key", key}, {"topologies", topologies}, {"points", points},
          {"isotropic_points", isotropic_points}, {"area", area}, {"E_min", E_min},  {"E_max", E_max},
          {"E_ratio", E_min > 0 ? E_max / E_min : 0.0}, {"nu_min", nu_min}, {"nu_max", nu_max}};
}

Json LibraryStats::to_json() const {
  Json fam = Json::array();
  for (const FamilyCoverage& f : families) fam.push_back(f.to_json());
  return {{"E_min", E_min},
          {"E_max", E_max},
          {"E_ratio", E_ratio},
          {"nu_min", nu_min},
          {"nu_max", nu_max},
          {"topologies", topologies},
          {"entries", entries},
          {"targets", targets},
          {"family", family},
          {"family_key", family_key},
          {"family_area", family_area},
          {"covered_area", covered_area},
          {"coarse_points", coarse_points},
          {"fine_points", fine_points},
          {"cpu_seconds", {{"coarse", cpu_seconds_coarse}, {"fine", cpu_seconds_fine}, {"map", cpu_seconds_map}}},
          {"median_fit_seconds", median_fit_seconds},
          {"families", fam}};
}

std::string LibraryBuildResult::summary() const {
  if (!library) return "stage " + pending + ": this shard is done; the stage waits for its other shards";
  const LibraryStats& s = library->stats;
  std::ostringstream o;
  o << s.entries << " entries from " << s.topologies.size() << " topologies of family " << s.family << " ("
    << s.family_key << "): E " << s.E_min << " .. " << s.E_max << " MPa (ratio " << s.E_ratio << "), nu " << s.nu_min
    << " .. " << s.nu_max;
  return o.str();
}

LibraryBuildResult build_library(const std::string& work_dir, const LibraryOptions& o, std::optional<ShardSpec> shard,
                                 const ProgressCallback& progress) {
  o.validate();
  StageLog log(progress);
  LibraryBuildResult result;
  const std::string shards_dir = (fs::path(work_dir) / "shards").string();
  const int threads = o.threads > 0 ? o.threads : std::max(1u, std::thread::hardware_concurrency());

  // Runs (a shard of) a stage; returns its merged results, or nullopt when shards are pending.
  // Local runs: `o.shards` shards for the sweeps (many small tasks); one target per shard for the
  // fits, which take a minute each, so that progress and resuming go target by target.
  auto run_stage = [&](const ShardedStage& stage, bool one_task_per_shard = false) -> std::optional<std::vector<Json>> {
    auto scope = log.stage(stage.name);
    if (shard) {
      if (auto merged = merge_shards(shards_dir, stage, shard->count)) return merged;
      run_shard(shards_dir, stage, *shard);
      return merge_shards(shards_dir, stage, shard->count);
    }
    const int n = shards_on_disk(shards_dir, stage)
                      .value_or(one_task_per_shard ? std::max(1, stage.tasks) : std::min(o.shards, std::max(1, stage.tasks)));
    run_missing_shards(shards_dir, stage, n, threads, log);
    return merge_shards(shards_dir, stage, n);
  };

  // Step 1: the coarse sweep.
  EnumerateOptions eo;
  const Enumeration en = enumerate_topologies(eo);
  std::vector<int> ids = o.topologies;
  if (ids.empty())
    for (const EnumeratedTopology& t : en.topologies) ids.push_back(t.id);
  for (int id : ids)
    if (id < 1 || id > static_cast<int>(en.topologies.size()))
      throw InputError("--topologies: no topology " + std::to_string(id) + " (1.." +
                       std::to_string(en.topologies.size()) + ")");
  ShardedStage coarse;
  coarse.name = "coarse";
  coarse.tasks = static_cast<int>(ids.size());
  coarse.fingerprint = text_fingerprint(
      Json({{"material", o.material.to_json()}, {"grid", o.coarse.to_json()}, {"topologies", ids}}).dump());
  coarse.run = [&](int i) { return sweep_topology(en.topologies[ids[i] - 1], o.coarse, o.material).to_json(); };
  const auto coarse_results = run_stage(coarse);
  if (!coarse_results) {
    result.pending = coarse.name;
    result.stages = log.times();
    return result;
  }

  Library lib;
  lib.material = o.material;
  lib.resolution = o.resolution;
  lib.fit_resolution = o.fit_max_resolution;
  LibraryStats& st = lib.stats;
  std::map<int, std::vector<SweepPoint>> iso;  // topology → its nearly isotropic points
  std::map<int, int> coarse_points_of;         // topology → its homogenized coarse points
  for (const Json& j : *coarse_results) {
    const TopologySweep s = TopologySweep::from_json(j);
    st.cpu_seconds_coarse += s.seconds;
    st.coarse_points += static_cast<int>(s.points.size());
    coarse_points_of[s.topology] = static_cast<int>(s.points.size());
    for (const SweepPoint& p : s.points)
      if (isotropic(p, o)) iso[s.topology].push_back(p);
  }

  // Steps 2–3: coverage per family, the largest chosen.
  const CoverageGrid grid;
  auto points_of = [&](int topology) {
    std::vector<EnuPoint> pts;
    for (const SweepPoint& p : iso[topology]) pts.push_back(enu(p.E, p.nu));
    return pts;
  };
  std::map<int, std::vector<int>> members;  // family → swept topologies
  for (int id : ids) members[en.topologies[id - 1].family].push_back(id);
  for (const auto& [family, topos] : members) {
    FamilyCoverage f;
    f.family = family;
    f.key = en.families[family].interface.key();
    f.topologies = static_cast<int>(topos.size());
    CoverageMask u;
    bool first = true;
    for (int t : topos) {
      f.points += coarse_points_of[t];
      for (const SweepPoint& p : iso[t]) {
        ++f.isotropic_points;
        f.E_min = first ? p.E : std::min(f.E_min, p.E);
        f.E_max = first ? p.E : std::max(f.E_max, p.E);
        f.nu_min = first ? p.nu : std::min(f.nu_min, p.nu);
        f.nu_max = first ? p.nu : std::max(f.nu_max, p.nu);
        first = false;
      }
      if (!iso[t].empty()) u = mask_union(u, coverage_of(points_of(t), grid));
    }
    f.area = u.empty() ? 0 : covered_cells(u) * grid.cell_area();
    st.families.push_back(f);
  }
  std::stable_sort(st.families.begin(), st.families.end(),
                   [](const FamilyCoverage& a, const FamilyCoverage& b) { return a.area > b.area; });
  if (st.families.empty() || st.families.front().area <= 0)
    throw InfeasibleError("texture library: no nearly isotropic pattern in the coarse sweep (" +
                          std::to_string(st.coarse_points) + " points)");
  int family = st.families.front().family;
  if (o.family >= 0) {
    if (!members.count(o.family)) throw InputError("--family " + std::to_string(o.family) + ": no topology of it was swept");
    family = o.family;
  }
  st.family = family;
  st.family_key = en.families[family].interface.key();

  // Step 4: the finer sweep of the family, then the covering set.
  const std::vector<int>& fam = members[family];
  ShardedStage fine;
  fine.name = "fine";
  fine.tasks = static_cast<int>(fam.size());
  Json fine_key = {{"grid", o.fine.to_json()}, {"family", family}};
  std::vector<SweepGrid> fine_grids{o.fine};
  if (o.extreme_variants > 0) {
    fine_grids.push_back(with_thicknesses(o.fine, o.thick_mm, o.extreme_variants));
    fine_grids.push_back(with_thicknesses(o.fine, {o.material.d_min_mm}, o.extreme_variants));
    fine_key["extremes"] = {fine_grids[1].to_json(), fine_grids[2].to_json()};
  }
  fine.fingerprint = text_fingerprint(coarse.fingerprint + fine_key.dump());
  fine.run = [&](int i) { return sweep_topology(en.topologies[fam[i] - 1], fine_grids, o.material).to_json(); };
  const auto fine_results = run_stage(fine);
  if (!fine_results) {
    result.pending = fine.name;
    result.stages = log.times();
    return result;
  }
  for (const Json& j : *fine_results) {
    const TopologySweep s = TopologySweep::from_json(j);
    st.cpu_seconds_fine += s.seconds;
    st.fine_points += static_cast<int>(s.points.size());
    for (const SweepPoint& p : s.points)
      if (isotropic(p, o)) iso[s.topology].push_back(p);
  }
  std::vector<int> candidates;
  std::vector<CoverageMask> masks;
  for (int t : fam)
    if (!iso[t].empty()) {
      candidates.push_back(t);
      masks.push_back(coverage_of(points_of(t), grid));
    }
  CoverageMask family_mask;
  for (const CoverageMask& m : masks) family_mask = mask_union(family_mask, m);
  st.family_area = covered_cells(family_mask) * grid.cell_area();
  const std::vector<int> chosen = greedy_cover(masks, o.cover_fraction, o.max_topologies);
  CoverageMask covered;
  for (int c : chosen) {
    const int t = candidates[c];
    st.topologies.push_back(t);
    covered = mask_union(covered, masks[c]);
    TopologyCoverage tc;
    tc.topology = t;
    tc.points = points_of(t);
    tc.hull = convex_hull(tc.points);
    tc.covered_cells = covered_cells(masks[c]);
    lib.coverage.push_back(tc);
  }
  st.covered_area = covered_cells(covered) * grid.cell_area();

  // Step 5: the target grid over the covered region's box, targets inside it, fitted.
  double e0 = 1e9, e1 = -1e9, n0 = 1e9, n1 = -1e9;
  for (int c = 0; c < grid.cells(); ++c)
    if (covered[c]) {
      const EnuPoint q = grid.center(c);
      e0 = std::min(e0, q[0]), e1 = std::max(e1, q[0]), n0 = std::min(n0, q[1]), n1 = std::max(n1, q[1]);
    }
  lib.log_e_step = (e1 - e0) / (o.grid_log_e - 1);
  lib.nu_step = (n1 - n0) / (o.grid_nu - 1);
  std::vector<EnuPoint> targets;
  std::vector<std::array<int, 2>> target_cells;  // lattice indices (i, j) of the targets
  auto lattice = [&](int i, int j) { return EnuPoint{e0 + i * lib.log_e_step, n0 + j * lib.nu_step}; };
  for (int j = 0; j < o.grid_nu; ++j)
    for (int i = 0; i < o.grid_log_e; ++i) {
      const EnuPoint q = lattice(i, j);
      const int ci = std::clamp(static_cast<int>((q[0] - grid.log_e_min) / (grid.log_e_max - grid.log_e_min) * grid.nx), 0, grid.nx - 1);
      const int cj = std::clamp(static_cast<int>((q[1] - grid.nu_min) / (grid.nu_max - grid.nu_min) * grid.ny), 0, grid.ny - 1);
      if (covered[cj * grid.nx + ci]) {
        targets.push_back(q);
        target_cells.push_back({i, j});
      }
    }
  st.targets = static_cast<int>(targets.size());
  std::vector<SweepPoint> seeds_all;
  for (int t : st.topologies) seeds_all.insert(seeds_all.end(), iso[t].begin(), iso[t].end());
  ShardedStage map;
  map.name = "map";
  map.tasks = static_cast<int>(targets.size());
  Json tj = Json::array();
  for (const EnuPoint& q : targets) tj.push_back({q[0], q[1]});
  map.fingerprint = text_fingerprint(fine.fingerprint + Json({{"options", o.to_json()}, {"targets", tj},
                                                              {"topologies", st.topologies}}).dump());
  map.run = [&](int i) {
    const EnuPoint q = targets[i];
    std::vector<SweepPoint> seeds = seeds_all;
    auto dist = [&](const SweepPoint& p) {
      const double u = (std::log10(p.E) - q[0]) / lib.log_e_step, v = (p.nu - q[1]) / lib.nu_step;
      return u * u + v * v;
    };
    std::stable_sort(seeds.begin(), seeds.end(),
                     [&](const SweepPoint& a, const SweepPoint& b) { return dist(a) < dist(b); });
    // The nearest seed always; further ones only within two grid steps (a farther seed
    // costs a long fit that seldom lands).
    size_t keep = 1;
    while (keep < seeds.size() && static_cast<int>(keep) < o.seeds_per_target && dist(seeds[keep]) <= 4.0) ++keep;
    seeds.resize(std::min(keep, seeds.size()));
    return fit_target(std::pow(10.0, q[0]), q[1], seeds, o, en.topologies).to_json();
  };
  const auto map_results = run_stage(map, true);
  if (!map_results) {
    result.pending = map.name;
    result.stages = log.times();
    return result;
  }
  std::vector<double> fit_seconds;
  std::map<std::array<int, 2>, int> tried;  // lattice cell → entry index, or −1 when no fit landed
  auto collect = [&](const std::vector<Json>& results, const std::vector<std::array<int, 2>>& cells) {
    for (size_t k = 0; k < results.size(); ++k) {
      const Json& j = results[k];
      st.cpu_seconds_map += j.at("seconds").get<double>();
      fit_seconds.push_back(j.at("seconds").get<double>());
      tried[cells[k]] = -1;
      if (j.at("ok").get<bool>()) {
        tried[cells[k]] = static_cast<int>(lib.entries.size());
        lib.entries.push_back(LibraryEntry::from_json(j.at("entry"), "library entry"));
      }
    }
  };
  collect(*map_results, target_cells);

  // Step 5, continued: the map grows beyond the sweeps' hulls, as far as the fits reach. Each
  // round targets the untried lattice cells next to an entry (E below the base material's, ν in
  // (−0.95, 0.495)), seeded from those neighbouring entries ("the nearest sweep point or grid
  // neighbour").
  std::string previous = map.fingerprint;
  for (int round = 1; round <= o.frontier_rounds; ++round) {
    std::vector<std::array<int, 2>> cells;
    std::vector<std::vector<SweepPoint>> seeds;
    const std::array<std::array<int, 2>, 4> steps{{{-1, 0}, {1, 0}, {0, -1}, {0, 1}}};
    for (const auto& [cell, entry] : tried) {
      if (entry < 0) continue;
      for (const auto& d : steps) {
        const std::array<int, 2> c{cell[0] + d[0], cell[1] + d[1]};
        const EnuPoint q = lattice(c[0], c[1]);
        if (tried.count(c) || std::find(cells.begin(), cells.end(), c) != cells.end()) continue;
        if (q[0] > std::log10(o.material.youngs_modulus_mpa) || q[0] < grid.log_e_min || q[1] <= -0.95 || q[1] >= 0.495)
          continue;
        cells.push_back(c);
        std::vector<SweepPoint> s;
        for (const auto& d2 : steps) {  // the target's neighbouring entries, in a fixed order
          const auto it = tried.find({c[0] + d2[0], c[1] + d2[1]});
          if (it == tried.end() || it->second < 0) continue;
          const LibraryEntry& e = lib.entries[it->second];
          SweepPoint p;
          p.topology = e.topology;
          p.parameters = e.pattern.parameters();
          p.E = e.E;
          p.nu = e.nu;
          p.anisotropy = e.anisotropy;
          s.push_back(p);
        }
        if (static_cast<int>(s.size()) > o.seeds_per_target) s.resize(o.seeds_per_target);
        seeds.push_back(s);
      }
    }
    if (cells.empty()) break;
    ShardedStage frontier;
    frontier.name = "frontier-" + std::to_string(round);
    frontier.tasks = static_cast<int>(cells.size());
    Json cj = Json::array();
    for (const auto& c : cells) cj.push_back({c[0], c[1]});
    frontier.fingerprint = text_fingerprint(previous + Json({{"round", round}, {"cells", cj}}).dump());
    frontier.run = [&](int i) {
      const EnuPoint q = lattice(cells[i][0], cells[i][1]);
      return fit_target(std::pow(10.0, q[0]), q[1], seeds[i], o, en.topologies).to_json();
    };
    const auto results = run_stage(frontier, true);
    if (!results) {
      result.pending = frontier.name;
      result.stages = log.times();
      return result;
    }
    st.targets += frontier.tasks;
    collect(*results, cells);
    previous = frontier.fingerprint;
  }
  st.median_fit_seconds = median(fit_seconds);
  st.entries = static_cast<int>(lib.entries.size());
  for (size_t k = 0; k < lib.entries.size(); ++k) {
    const LibraryEntry& e = lib.entries[k];
    st.E_min = k ? std::min(st.E_min, e.E) : e.E;
    st.E_max = k ? std::max(st.E_max, e.E) : e.E;
    st.nu_min = k ? std::min(st.nu_min, e.nu) : e.nu;
    st.nu_max = k ? std::max(st.nu_max, e.nu) : e.nu;
  }
  st.E_ratio = st.E_min > 0 ? st.E_max / st.E_min : 0;
  result.library = std::move(lib);
  result.stages = log.times();
  return result;
}

void write_library(const Library& lib, const LibraryOptions& options, const std::string& dir) {
  Json j = Json::object();
  j["format"] = "fabkit-texture-library";
  j["version"] = 1;
  j["material"] = lib.material.to_json();
  j["options"] = options.to_json();
  j["options"]["frontier_rounds"] = options.frontier_rounds;  // not in to_json(): no stage's input
  j["grid_step"] = {{"log10_E", lib.log_e_step}, {"nu", lib.nu_step}};
  j["stats"] = lib.stats.to_json();
  Json cov = Json::array();
  for (const TopologyCoverage& c : lib.coverage) {
    Json pts = Json::array(), hull = Json::array();
    for (const EnuPoint& p : c.points) pts.push_back({p[0], p[1]});
    for (const EnuPoint& p : c.hull) hull.push_back({p[0], p[1]});
    cov.push_back({{"topology", c.topology}, {"covered_cells", c.covered_cells}, {"points", pts}, {"hull", hull}});
  }
  j["coverage"] = cov;
  Json entries = Json::array();
  for (const LibraryEntry& e : lib.entries) entries.push_back(e.to_json());
  j["entries"] = entries;
  std::error_code ec;
  fs::create_directories(dir, ec);
  write_text_file((fs::path(dir) / "library.json").string(), j.dump(1) + "\n");
  write_text_file((fs::path(dir) / "coverage.svg").string(), coverage_svg(lib));
}

std::string default_library_path() {
  if (const char* env = std::getenv("FABKIT_TEXTURE_LIBRARY")) return env;
  return FABKIT_DEFAULT_TEXTURE_LIBRARY;
}

Library read_library(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot read the library");
  std::stringstream ss;
  ss << in.rdbuf();
  const Json j = Json::parse(ss.str(), nullptr, false);
  if (j.is_discarded()) throw InputError(path + ": not JSON");
  if (!j.is_object() || j.value("format", "") != "fabkit-texture-library" || j.value("version", 0) != 1)
    throw InputError(path + ": not a fabkit texture library (format fabkit-texture-library, version 1)");
  Library lib;
  try {
    const Json& m = j.at("material");
    lib.material.youngs_modulus_mpa = m.at("E").get<double>();
    lib.material.poisson_ratio = m.at("nu").get<double>();
    lib.material.cell_size_mm = m.at("cell_size_mm").get<double>();
    lib.material.d_min_mm = m.at("d_min_mm").get<double>();
    lib.resolution = j.at("options").value("resolution", 0);
    lib.fit_resolution = j.at("options").value("fit_max_resolution", 32);
    lib.log_e_step = j.at("grid_step").at("log10_E").get<double>();
    lib.nu_step = j.at("grid_step").at("nu").get<double>();
    for (const Json& c : j.at("coverage")) {
      TopologyCoverage tc;
      tc.topology = c.at("topology").get<int>();
      tc.covered_cells = c.at("covered_cells").get<int>();
      for (const Json& p : c.at("points")) tc.points.push_back({p.at(0).get<double>(), p.at(1).get<double>()});
      for (const Json& p : c.at("hull")) tc.hull.push_back({p.at(0).get<double>(), p.at(1).get<double>()});
      lib.coverage.push_back(tc);
    }
    int k = 0;
    for (const Json& e : j.at("entries"))
      lib.entries.push_back(LibraryEntry::from_json(e, path + ": /entries/" + std::to_string(k++) + "/pattern"));
    const Json& s = j.at("stats");
    lib.stats.E_min = s.at("E_min").get<double>();
    lib.stats.E_max = s.at("E_max").get<double>();
    lib.stats.E_ratio = s.at("E_ratio").get<double>();
    lib.stats.nu_min = s.at("nu_min").get<double>();
    lib.stats.nu_max = s.at("nu_max").get<double>();
    lib.stats.entries = s.at("entries").get<int>();
    lib.stats.family = s.at("family").get<int>();
    lib.stats.family_key = s.at("family_key").get<std::string>();
    lib.stats.topologies = s.at("topologies").get<std::vector<int>>();
  } catch (const Json::exception& e) {
    throw InputError(path + ": " + e.what());
  }
  if (!(lib.log_e_step > 0) || !(lib.nu_step > 0)) throw InputError(path + ": grid_step must be > 0");
  if (lib.entries.empty()) throw InputError(path + ": the library has no entries");
  return lib;
}

LookupResult lookup(const Library& lib, double E, double nu) {
  if (!(E > 0) || !(nu > -1 && nu < 0.5)) throw InputError("lookup: E must be > 0 and nu in (-1, 0.5)");
  LookupResult r;
  double best = 1e300;
  for (size_t k = 0; k < lib.entries.size(); ++k) {
    const LibraryEntry& e = lib.entries[k];
    const double u = (std::log10(e.E) - std::log10(E)) / lib.log_e_step, v = (e.nu - nu) / lib.nu_step;
    const double d = std::sqrt(u * u + v * v);
    if (d < best) {
      best = d;
      r.entry = static_cast<int>(k);
    }
  }
  r.distance = best;
  r.inside = best <= 1.0;
  return r;
}

LookupPatternResult lookup_pattern(const Library& lib, const std::string& name, double E, double nu,
                                   const LookupOptions& options, const ProgressCallback& progress) {
  LookupPatternResult r;
  r.hit = lookup(lib, E, nu);
  r.target_E = E;
  r.target_nu = nu;
  const LibraryEntry& entry = lib.entries[r.hit.entry];
  if (!r.hit.inside)
    throw InfeasibleError(name + ": E " + std::to_string(E) + " MPa, nu " + std::to_string(nu) +
                          " is outside the library's coverage; the nearest covered point is E " +
                          std::to_string(entry.E) + " MPa, nu " + std::to_string(entry.nu) + " (topology " +
                          std::to_string(entry.topology) + ", " + std::to_string(r.hit.distance) + " grid steps away)");
  r.pattern = entry.pattern;
  if (options.fit) {
    TwoLevelFitOptions f;
    f.fit = fit_options(lib.material);
    f.fit.max_iterations = options.max_iterations;
    f.coarse_resolution = options.coarse_resolution > 0 ? options.coarse_resolution : lib.fit_resolution;
    f.fine_resolution = lib.resolution;
    // The entries by distance in grid steps; the nearest first.
    std::vector<std::pair<double, int>> order;
    for (size_t k = 0; k < lib.entries.size(); ++k) {
      const LibraryEntry& e = lib.entries[k];
      const double u = (std::log10(e.E) - std::log10(E)) / lib.log_e_step, v = (e.nu - nu) / lib.nu_step;
      order.push_back({std::sqrt(u * u + v * v), static_cast<int>(k)});
    }
    std::sort(order.begin(), order.end());
    StageLog log(progress);
    {
      auto stage = log.stage("fit");
      for (size_t k = 0; k < order.size() && static_cast<int>(k) < std::max(1, options.seeds); ++k) {
        if (k > 0 && order[k].first > 1.5) break;
        TwoLevelFitResult fit = fit_two_level(lib.entries[order[k].second].pattern, FitTarget::isotropic(E, nu), f, progress);
        if (!r.fit || fit.fine.relative_error < r.fit->fine.relative_error || (fit.reached && !r.fit->reached)) {
          r.hit.entry = order[k].second;
          r.hit.distance = order[k].first;
          r.fit = std::move(fit);
        }
        if (r.fit->reached) break;
      }
    }
    r.pattern = r.fit->pattern;
    r.reached = r.fit->reached;
    r.stages = log.times();
  }
  return r;
}

Json LookupPatternResult::to_json(const Library& lib) const {
  const LibraryEntry& e = lib.entries[hit.entry];
  Json j = {{"target", {{"E", target_E}, {"nu", target_nu}}},
            {"entry", {{"index", hit.entry}, {"topology", e.topology}, {"E", e.E}, {"nu", e.nu}, {"G", e.G},
                       {"anisotropy", e.anisotropy}}},
            {"distance", hit.distance}};
  if (fit) {
    Json f = fit->coarse.stats.to_json();  // the last coarse fit
    const FitIterate& it = fit->fine;
    f["E"] = it.E;
    f["nu"] = it.nu;
    f["G"] = it.G;
    f["anisotropy"] = it.anisotropy;
    f["relative_error"] = it.relative_error;
    f["reached"] = fit->reached;
    f["resolution"] = fit->fine_resolution;
    f["coarse_resolution"] = fit->coarse.stats.resolution;
    f["corrections"] = fit->corrections;
    f["fine_evaluations"] = fit->fine_evaluations;
    f["gradient_evaluations"] = fit->gradient_evaluations;
    f["seconds"] = fit->seconds;
    j["fit"] = f;
  }
  return j;
}

std::string LookupPatternResult::summary(const Library& lib) const {
  const LibraryEntry& e = lib.entries[hit.entry];
  std::string s = "entry " + std::to_string(hit.entry) + " (topology " + std::to_string(e.topology) + ", E " +
                  std::to_string(e.E) + " MPa, nu " + std::to_string(e.nu) + ")";
  if (fit)
    s += ", fitted to E " + std::to_string(fit->fine.E) + " MPa, nu " + std::to_string(fit->fine.nu) + ", A " +
         std::to_string(fit->fine.anisotropy) + " (error " + std::to_string(100 * fit->fine.relative_error) +
         " % at resolution " + std::to_string(fit->fine_resolution) + ")";
  return s;
}

}  // namespace fabkit::texture
