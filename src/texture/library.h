// `texture library build` and `texture lookup` as library calls: the material library of thesis
// §5.3 "Searching the space of topologies", steps 1–5.
//   1. coarse sweep    every enumerated topology on the coarse grid (library_sweep.h), homogenized;
//   2. isotropy filter the points with isotropy_min < A < isotropy_max;
//   3. family choice   per interface family (§5.3 "Tileability"), the union of its topologies'
//                      coverages (coverage.h); the family covering the largest area is chosen
//                      (the thesis picked it by hand from the same estimates);
//   4. covering set    a finer sweep of that family's topologies (plus points with every bar
//                      thick or every bar at d_min, the ends of the E range), then the greedy
//                      minimal set of topologies covering cover_fraction of the family's region;
//   5. lookup map      the covering topologies fitted (fit.h, eqs. 5.8–5.10) to a grid of isotropic
//                      targets evenly spaced in (log E, ν) inside the covered region, each seeded
//                      from the nearest nearly isotropic sweep points; then frontier rounds fit
//                      the untried grid cells next to entries, seeded from those entries.
// Steps 1, 4 (the finer sweep) and 5 (map, frontier-1, ...) are sharded stages (core/shards.h): their results live in
// WORK/shards/{coarse,fine,map,frontier-R}/ and are reused by every later run with the same inputs.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/output.h"
#include "core/progress.h"
#include "core/report.h"
#include "core/shards.h"
#include "texture/coverage.h"
#include "texture/fit.h"
#include "texture/fit_two_level.h"
#include "texture/library_sweep.h"
#include "texture/pattern.h"

namespace fabkit::texture {

struct LibraryOptions {
  SweepMaterial material;       //!< thesis §5.2: E_b 200 MPa, ν_b 0.35, 5 mm cells, d_min 0.3 mm
  std::vector<int> topologies;  //!< ids of the topologies to sweep; empty: every enumerated one
  SweepGrid coarse{{0.2, 0.35, 0.5, 0.65, 0.8}, {0.3, 0.7}, 6, 400, 16};  //!< step 1 (thesis values)
  SweepGrid fine{{0.15, 0.25, 0.35, 0.45, 0.55, 0.65, 0.75, 0.85}, {0.3, 0.4, 0.5, 0.6, 0.7, 0.85, 1.0}, 24, 400, 16};
  //! Step 4, the ends of the range: per topology, up to `extreme_variants` more fine-grid points
  //! with every bar thick (each node orbit's thickness from `thick_mm`) and as many with every bar
  //! at d_min. The fine grid draws each orbit's thickness on its own, so it seldom makes all bars
  //! thick or all thin at once, and those are the family's stiffest and softest patterns (thicker
  //! bars reach E ≈ 100 MPa at A ≈ 1 where 1 mm bars stop at 30 MPa). 0: off.
  int extreme_variants = 8;
  std::vector<double> thick_mm = {1.4, 2.0, 2.5};
  double isotropy_min = 0.8, isotropy_max = 1.2;  //!< step 2 (thesis)
  int family = -1;                                 //!< step 3: a family id to force; −1: largest coverage
  int max_topologies = 6;                          //!< step 4 (the thesis kept 6)
  double cover_fraction = 0.99;                    //!< step 4: of the family's region
  int grid_log_e = 12, grid_nu = 8;                //!< step 5: targets per axis over the region's box
  int seeds_per_target = 2;                        //!< step 5: fits tried per target at most
  //! Step 5: rounds that grow the map into the untried grid cells next to its entries, seeded
  //! from those entries (the fits often reach beyond the sweeps' hulls).
  int frontier_rounds = 3;
  int fit_max_iterations = 20;
  int fit_max_resolution = 32;  //!< the fits' meshes at most; checked at `resolution` (fit_two_level.h)
  //! Mesher resolution of the entries' figures (and of `texture lookup`'s fit); 0: each
  //! pattern's automatic one, what `texture homogenize` and `texture fit` use by default.
  int resolution = 0;
  double tolerance = 0.02;              //!< an entry's ‖S^H − S*‖_F / ‖S*‖_F at most
  double anisotropy_tolerance = 0.05;   //!< an entry's |A − 1| at most
  int shards = 16;   //!< shards per stage for local runs (a stage already on disk keeps its count)
  int threads = 0;   //!< local worker threads; 0: the hardware's
  void validate() const;  //!< InputError naming the CLI's option
  Json to_json() const;
};

struct LibraryEntry {
  int topology = 0;
  Pattern pattern;
  double target_E = 0, target_nu = 0;
  double E = 0, nu = 0, G = 0, anisotropy = 0;  //!< at the automatic mesher resolution
  double relative_error = 0;                    //!< ‖S^H − S*‖_F / ‖S*‖_F, same
  int resolution = 0;
  Json to_json() const;
  static LibraryEntry from_json(const Json& j, const std::string& what);
};

struct FamilyCoverage {
  int family = 0;
  std::string key;
  int topologies = 0;        //!< members swept
  int points = 0;            //!< homogenized coarse points
  int isotropic_points = 0;  //!< of those, inside the isotropy band
  double area = 0;           //!< of the union of the members' coverages (decades × ν)
  double E_min = 0, E_max = 0, nu_min = 0, nu_max = 0;  //!< over the isotropic points
  Json to_json() const;
};

struct TopologyCoverage {
  int topology = 0;
  std::vector<EnuPoint> points;  //!< nearly isotropic points (coarse and fine)
  std::vector<EnuPoint> hull;
  int covered_cells = 0;
};

struct LibraryStats {
  double E_min = 0, E_max = 0, E_ratio = 0, nu_min = 0, nu_max = 0;  //!< over the entries
  std::vector<int> topologies;  //!< the covering set, in pick order
  int entries = 0, targets = 0;
  int family = 0;
  std::string family_key;
  double family_area = 0, covered_area = 0;  //!< decades × ν
  std::vector<FamilyCoverage> families;      //!< every family swept, largest area first
  int coarse_points = 0, fine_points = 0;
  double cpu_seconds_coarse = 0, cpu_seconds_fine = 0, cpu_seconds_map = 0;  //!< sums over tasks
  double median_fit_seconds = 0;  //!< per target tried
  Json to_json() const;
};

struct Library {
  std::vector<LibraryEntry> entries;
  LibraryStats stats;
  double log_e_step = 0, nu_step = 0;      //!< spacing of the target grid
  std::vector<TopologyCoverage> coverage;  //!< the covering set's, pick order
  SweepMaterial material;
  int resolution = 0;      //!< LibraryOptions::resolution
  int fit_resolution = 32;  //!< LibraryOptions::fit_max_resolution
};

struct LibraryBuildResult {
  std::optional<Library> library;  //!< set when every stage is done
  std::string pending;             //!< else the stage whose other shards are still running
  std::vector<StageTime> stages;
  std::string summary() const;
};

//! Step 5's fit of the isotropic target (E, ν) from one sweep point, as the lookup map runs it:
//! the two-level fit (fit_two_level.h) on meshes of at most options.fit_max_resolution, checked
//! at options.resolution. Throws as fit_two_level does (InputError, InfeasibleError).
TwoLevelFitResult fit_from_seed(const SweepPoint& seed, double E, double nu, const LibraryOptions& options,
                                const std::vector<EnumeratedTopology>& topologies);

//! Runs the stages in order under `work_dir` (shards in work_dir/shards). Without `shard`, every
//! missing shard runs here on options.threads threads. With one, the first stage not complete
//! on disk runs only that shard, and the result is pending unless that completed the build.
LibraryBuildResult build_library(const std::string& work_dir, const LibraryOptions& options,
                                 std::optional<ShardSpec> shard = std::nullopt,
                                 const ProgressCallback& progress = {});

//! library.json (options, stats, entries, coverage) and coverage.svg (Fig. 5.3) into `dir`.
void write_library(const Library& library, const LibraryOptions& options, const std::string& dir);

//! The shipped library: $FABKIT_TEXTURE_LIBRARY if set, else data/texture-library/library.json
//! of the source tree this was built from.
std::string default_library_path();

//! Reads library.json; InputError "PATH: what" when it is not one.
Library read_library(const std::string& path);

struct LookupResult {
  int entry = -1;          //!< index of the nearest entry
  double distance = 0;     //!< in target-grid steps of (log E, ν)
  bool inside = false;     //!< distance ≤ 1: the target lies in the covered region
};

//! The nearest entry to the isotropic target (E, ν) in (log E, ν), in grid steps.
LookupResult lookup(const Library& library, double youngs_modulus_mpa, double poisson_ratio);

struct LookupOptions {
  bool fit = true;          //!< fit the nearest entry to the exact target (else return it as is)
  int max_iterations = 20;  //!< of that fit
  //! The fit's meshes at most (fit_two_level.h), checked at the library's resolution; 0: the
  //! library's fit_max_resolution.
  int coarse_resolution = 0;
  //! Entries tried as the fit's start, nearest first, within 1.5 grid steps (the nearest always),
  //! until one reaches the target.
  int seeds = 3;
};

struct LookupPatternResult {
  LookupResult hit;  //!< the entry the result starts from (the nearest unless its fit missed)
  double target_E = 0, target_nu = 0;
  Pattern pattern;               //!< the fitted pattern (or the entry's)
  std::optional<TwoLevelFitResult> fit;  //!< when options.fit
  bool reached = true;           //!< the fit met the library's tolerance (true without a fit)
  std::vector<StageTime> stages;
  //! report.json stats: target {E, nu}, entry {index, topology, E, nu, G, anisotropy}, distance,
  //! and fit (the last coarse fit's FitStats, with E, nu, G, anisotropy, relative_error, reached
  //! and resolution of the fine check) when fitted.
  Json to_json(const Library& library) const;
  std::string summary(const Library& library) const;
};

//! `texture lookup`: the nearest entry, fitted to the target with the library's material on
//! coarse meshes and checked at the library's resolution (fit_two_level.h). InfeasibleError "NAME: ... outside the library's coverage; the nearest covered
//! point is ..." when the nearest entry is more than one grid step away.
LookupPatternResult lookup_pattern(const Library& library, const std::string& name, double youngs_modulus_mpa,
                                   double poisson_ratio, const LookupOptions& options = {},
                                   const ProgressCallback& progress = {});

}  // namespace fabkit::texture
