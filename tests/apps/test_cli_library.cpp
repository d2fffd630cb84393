// `fabkit texture library build` and `fabkit texture lookup` on a small library (7 topologies of
// one interface family, coarse meshes, one frontier round; built by a ctest fixture): a build run as shards in any order equals the
// single-process build entry for entry, a rerun reuses every shard, lookups inside the coverage
// return printable patterns whose C^H is within 2 % of the target (checked by `texture
// homogenize`, the thesis's criterion of §5.3), and bad input is refused.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <chrono>
#include <cmath>

#include "apps/cli_helpers.h"

namespace fabkit {
namespace {

nlohmann::json read_json(const std::string& path) { return nlohmann::json::parse(slurp(path)); }

// ‖S − S*‖_F / ‖S*‖_F for a Voigt stiffness C against the isotropic (E, ν), in the tensor norm
// (shear rows and columns of the engineering-shear Voigt compliance weigh ½).
double relative_compliance_error(const nlohmann::json& c, double E, double nu) {
  Eigen::Matrix<double, 6, 6> C;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) C(i, j) = c[i][j].get<double>();
  const Eigen::Matrix<double, 6, 6> S = C.inverse();
  Eigen::Matrix<double, 6, 6> T = Eigen::Matrix<double, 6, 6>::Zero();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) T(i, j) = i == j ? 1 / E : -nu / E;
    T(i + 3, i + 3) = 2 * (1 + nu) / E;
  }
  auto norm = [](const Eigen::Matrix<double, 6, 6>& m) {
    double s = 0;
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 6; ++j) s += std::pow(m(i, j) * (i < 3 ? 1 : 0.5) * (j < 3 ? 1 : 0.5), 2) * (i < 3 ? 1 : 2) * (j < 3 ? 1 : 2);
    return std::sqrt(s);
  };
  return norm(S - T) / norm(T);
}

#ifndef FABKIT_SLOW_TESTS

// The small library, built once by the fixture test CliLibrary.BuildTheSmallLibrary
// (tests/CMakeLists.txt) in a single process with one thread; FABKIT_TEST_LIBRARY names its
// folder: lib/ and the build's options, options.txt.
std::string fixture_dir() {
  const char* d = std::getenv("FABKIT_TEST_LIBRARY");
  return d ? d : "";
}
std::string small_library() {
  const std::string d = fixture_dir() + "/lib";
  EXPECT_TRUE(fs::exists(d + "/library.json")) << "run through ctest: the fixture builds " << d;
  return d;
}
std::string small_options() {
  std::string s = slurp(fixture_dir() + "/options.txt");
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.pop_back();
  EXPECT_FALSE(s.empty());
  return " " + s;
}

TEST(CliLibrary, BuildWritesTheLibraryItsFigureAndItsReport) {
  const std::string d = small_library();
  const auto lib = read_json(d + "/library.json");
  EXPECT_EQ(lib["format"], "fabkit-texture-library");
  const auto& s = lib["stats"];
  ASSERT_GE(s["entries"].get<int>(), 2);
  for (const char* key : {"E_min", "E_max", "E_ratio", "nu_min", "nu_max", "topologies", "entries", "cpu_seconds",
                          "families"})
    EXPECT_TRUE(s.contains(key)) << key;
  EXPECT_NEAR(s["E_ratio"].get<double>(), s["E_max"].get<double>() / s["E_min"].get<double>(), 1e-9);
  EXPECT_LE(s["topologies"].size(), 6u);
  // Every entry is a pattern of one family, isotropic within the thesis's tolerances.
  for (const auto& e : lib["entries"]) {
    EXPECT_LE(e["relative_error"].get<double>(), 0.02);
    EXPECT_LE(std::abs(e["anisotropy"].get<double>() - 1), 0.05);
    EXPECT_EQ(e["pattern"]["format"], "fabkit-pattern");
  }
  EXPECT_EQ(slurp(d + "/coverage.svg").rfind("<svg", 0), 0u);
  EXPECT_EQ(read_json(d + "/report.json")["results"]["stats"]["entries"], s["entries"]);
}

TEST(CliLibrary, ShardsInAnyOrderGiveTheSameLibraryAndARerunReusesThem) {
  const std::string one = small_library();
  const std::string kSmall = small_options();
  const std::string d = testing::temp_dir() + "/sharded";
  // Two shards per stage (coarse, fine, map, frontier-1), each run in reverse order, until the
  // library is there.
  for (int round = 0; round < 6 && !fs::exists(d + "/library.json"); ++round)
    for (int k = 1; k >= 0; --k) {
      const RunResult r = run("texture library build -q -o " + d + kSmall + " --shard " + std::to_string(k) + "/2");
      ASSERT_EQ(r.code, 0) << r.err;
    }
  ASSERT_TRUE(fs::exists(d + "/library.json"));
  const auto a = read_json(one + "/library.json"), b = read_json(d + "/library.json");
  EXPECT_EQ(a["entries"], b["entries"]);
  EXPECT_EQ(a["coverage"], b["coverage"]);
  EXPECT_EQ(a["stats"]["topologies"], b["stats"]["topologies"]);
  // A rerun finds every shard on disk and computes nothing: the map's shard files stay as they are.
  const auto before = fs::last_write_time(d + "/shards/map/shard-0-of-2.json");
  const RunResult again = run("texture library build -q -o " + d + kSmall);
  ASSERT_EQ(again.code, 0) << again.err;
  EXPECT_EQ(fs::last_write_time(d + "/shards/map/shard-0-of-2.json"), before);
  EXPECT_EQ(read_json(d + "/library.json")["entries"], a["entries"]);
  const auto stages = read_json(d + "/report.json")["stages"];
  for (const auto& st : stages) EXPECT_LT(st["seconds"].get<double>(), 5.0) << st.dump();
}

TEST(CliLibrary, LookupInsideTheCoverageGivesAPrintablePatternWithinTwoPercent) {
  const std::string d = small_library();
  const auto lib = read_json(d + "/library.json");
  const auto& e = lib["entries"][0];
  // Half a grid step off the entry in both axes, towards the middle of the covered range (an
  // entry can sit on the coverage's edge).
  const auto& ls = lib["stats"];
  const double mid_log_e = 0.5 * (std::log10(ls["E_min"].get<double>()) + std::log10(ls["E_max"].get<double>()));
  const double mid_nu = 0.5 * (ls["nu_min"].get<double>() + ls["nu_max"].get<double>());
  const double de = std::log10(e["E"].get<double>()) > mid_log_e ? -0.5 : 0.5;
  const double dnu = e["nu"].get<double>() > mid_nu ? -0.5 : 0.5;
  const double E = e["E"].get<double>() * std::pow(10.0, de * lib["grid_step"]["log10_E"].get<double>());
  const double nu = e["nu"].get<double>() + dnu * lib["grid_step"]["nu"].get<double>();
  const std::string out = testing::temp_dir();
  char args[160];
  std::snprintf(args, sizeof args, " --E %.6gMPa --nu %.6g", E, nu);
  const RunResult r = run("texture lookup -q " + d + args + " -o " + out + "/l");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto st = stats_of(out + "/l");
  EXPECT_LE(st["distance"].get<double>(), 1.0);
  EXPECT_TRUE(st["fit"]["reached"].get<bool>());
  // The pattern tiles (the printability checks run there) and homogenizes to the target.
  ASSERT_EQ(run("texture tile -q " + out + "/l/pattern.json --cells 2x2x1 --resolution 12 -o " + out + "/t").code, 0);
  const RunResult h = run("texture homogenize -q " + out + "/l/pattern.json --resolution 12 -o " + out + "/h");
  ASSERT_EQ(h.code, 0) << h.err;
  EXPECT_LE(relative_compliance_error(stats_of(out + "/h")["C"], E, nu), 0.02);
  // --no-fit returns the nearest entry itself, the one the fit started from.
  ASSERT_EQ(run("texture lookup -q " + d + args + " --no-fit -o " + out + "/n").code, 0);
  const int index = st["entry"]["index"].get<int>();
  EXPECT_EQ(read_json(out + "/n/pattern.json"), lib["entries"][index]["pattern"]);
}

TEST(CliLibrary, LookupOutsideTheCoverageAndBadInputAreRefused) {
  const std::string d = small_library();
  const std::string out = testing::temp_dir();
  // Stiffer than anything in the library: exit 3, naming the nearest covered point.
  expect_refused("texture lookup " + d + " --E 150MPa --nu 0.3", 3, "nearest covered point");
  // Malformed libraries and options: exit 2.
  write_file(out + "/bad.json", "{\"format\": \"fabkit-texture-library\", \"version\": 1}");
  expect_refused("texture lookup " + out + "/bad.json --E 3MPa --nu 0.3", 2, "bad.json");
  write_file(out + "/notjson.json", "{");
  expect_refused("texture lookup " + out + "/notjson.json --E 3MPa --nu 0.3", 2, "notjson.json");
  expect_refused("texture lookup " + out + "/missing.json --E 3MPa --nu 0.3", 2, "missing.json");
  expect_refused("texture lookup " + d + " --E 3MPa --nu 0.7", 2, "--nu");
  expect_refused("texture library build --shard 2/2", 2, "--shard");
  expect_refused("texture library build --topologies 0,9999", 2, "--topologies");
  expect_refused("texture library build --grid 1 5", 2, "--grid");
}

#else

TEST(CliLibrarySlow, ShippedLibraryLookupsTileAndHomogenizeWithinTwoPercent) {
  // Three targets inside the shipped library's coverage (half a grid step from its softest,
  // middle and stiffest entries, towards the middle of the range), at the default automatic
  // resolution: each lookup tiles (with the printability checks) and homogenizes within 2 %.
  const std::string lib = std::string(testing::source_dir()) + "/data/texture-library/library.json";
  const auto l = read_json(lib);
  auto entries = l["entries"];
  ASSERT_GE(entries.size(), 3u);
  std::vector<nlohmann::json> sorted(entries.begin(), entries.end());
  std::sort(sorted.begin(), sorted.end(), [](const auto& a, const auto& b) { return a["E"] < b["E"]; });
  const double step_e = l["grid_step"]["log10_E"].get<double>(), step_nu = l["grid_step"]["nu"].get<double>();
  const std::string out = testing::temp_dir();
  int k = 0;
  for (const auto* e : {&sorted.front(), &sorted[sorted.size() / 2], &sorted.back()}) {
    const double dir = e == &sorted.back() ? -1 : 1;
    const double E = (*e)["E"].get<double>() * std::pow(10.0, 0.5 * dir * step_e);
    const double nu = (*e)["nu"].get<double>() + (((*e)["nu"].get<double>() > 0.2) ? -0.5 : 0.5) * step_nu;
    char args[160];
    std::snprintf(args, sizeof args, " --E %.6gMPa --nu %.6g", E, nu);
    const std::string d = out + "/" + std::to_string(k++);
    fs::create_directories(d);
    const RunResult r = run("texture lookup -q " + lib + args + " -o " + d + "/l");
    ASSERT_EQ(r.code, 0) << args << ": " << r.err;
    ASSERT_EQ(run("texture tile -q " + d + "/l/pattern.json --cells 2x2x1 -o " + d + "/t").code, 0) << args;
    const RunResult h = run("texture homogenize -q " + d + "/l/pattern.json -o " + d + "/h");
    ASSERT_EQ(h.code, 0) << h.err;
    const double err = relative_compliance_error(stats_of(d + "/h")["C"], E, nu);
    std::printf("target%s: entry E %.4g nu %.3g, fitted error %.3f %%\n", args, (*e)["E"].get<double>(),
                (*e)["nu"].get<double>(), 100 * err);
    EXPECT_LE(err, 0.02) << args;
  }
}

#endif

}  // namespace
}  // namespace fabkit
