// End-to-end tests of the fabkit binary: exit codes, one-line messages, nothing left behind.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>
#include <utility>
#include <vector>

#include "apps/cli_helpers.h"
#include "glb_reader.h"
#include "testing.h"

namespace fabkit {
namespace {


// Two closed tetrahedra side by side: a clean mesh of 2 components.
const char* kTwoTetrahedraOff =
    "OFF\n8 8 0\n0 0 0\n10 0 0\n0 10 0\n0 0 10\n50 0 0\n60 0 0\n50 10 0\n50 0 10\n"
    "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n3 4 6 5\n3 4 5 7\n3 4 7 6\n3 5 6 7\n";

// Bad input: exit 2, one line on stderr naming the file, nothing on stdout, no output written.
void expect_rejected(const std::string& file, const std::string& expect_in_message = "") {
  const std::string outdir = testing::temp_dir();
  const RunResult info = run("info -q " + file);
  EXPECT_EQ(info.code, 2) << file << ": " << info.err;
  EXPECT_EQ(count_lines(info.err), 1) << info.err;
  EXPECT_TRUE(info.out.empty()) << info.out;
  // Without -q progress lines may precede it, but the error itself is still a single line.
  const RunResult verbose = run("info " + file);
  EXPECT_EQ(verbose.code, 2);
  EXPECT_EQ(count_lines(verbose.err.substr(verbose.err.find("fabkit: error"))), 1) << verbose.err;
  EXPECT_NE(info.err.find(file), std::string::npos) << info.err;
  if (!expect_in_message.empty()) {
    EXPECT_NE(info.err.find(expect_in_message), std::string::npos) << info.err;
  }
  const RunResult repair = run("repair " + file + " -o " + outdir + "/fixed -q");
  EXPECT_EQ(repair.code, 2) << repair.err;
  EXPECT_TRUE(fs::is_empty(outdir)) << "partial output left behind for " << file;
}

TEST(Cli, BadInputsExitWithCode2AndOneLine) {
  const std::string d = testing::temp_dir();
  write_file(d + "/empty.off", "");
  write_file(d + "/magic.off", "OFX\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  write_file(d + "/nan.off", "OFF\n3 1 0\n0 0 0\nnan 0 0\n0 1 0\n3 0 1 2\n");
  write_file(d + "/inf.obj", "v 0 0 0\nv inf 0 0\nv 0 1 0\nf 1 2 3\n");
  write_file(d + "/range.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n");
  write_file(d + "/two.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n");
  write_file(d + "/two.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n");
  // Binary STL claiming 10 triangles but holding 1.
  std::string stl(80, ' ');
  const std::uint32_t n = 10;
  stl.append(reinterpret_cast<const char*>(&n), 4);
  stl.append(50, '\0');
  write_file(d + "/truncated.stl", stl);
  write_file(d + "/truncated.ply",
             "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
             "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n" +
                 std::string(20, '\0'));
  write_file(d + "/unknown.xyz", "1 2 3\n");
  expect_rejected(d + "/empty.off", "empty");
  expect_rejected(d + "/magic.off");
  expect_rejected(d + "/nan.off", "line 4");
  expect_rejected(d + "/inf.obj", "line 2");
  expect_rejected(d + "/range.off", "line 6");
  expect_rejected(d + "/two.off");
  expect_rejected(d + "/two.obj");
  expect_rejected(d + "/truncated.stl");
  expect_rejected(d + "/truncated.ply");
  expect_rejected(d + "/unknown.xyz");
  expect_rejected(d + "/missing.off");
}

// The temporary outputs in `dir` (".NAME.tmp-PID-HOST-XXXXXX"), by name.
std::vector<std::string> temporary_outputs(const std::string& dir) {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind('.', 0) == 0 && name.find(".tmp-") != std::string::npos) names.push_back(name);
  }
  return names;
}

// Ctrl-C (SIGINT) or a kill (SIGTERM) in the middle of a run: the unfinished output folder goes
// and the run ends by that signal. A temporary folder left by a process that no longer runs
// (killed with SIGKILL, say) is removed by the next run writing beside it; a live one is not.
TEST(Cli, InterruptedRunsLeaveNothingAndStaleOutputsAreRemoved) {
  const std::string d = testing::temp_dir();
  std::string seen;  // a temporary folder's name, as the run made it
  for (const int sig : {SIGINT, SIGTERM}) {
    const pid_t pid = fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      signal(SIGINT, SIG_DFL);  // whatever the test runner ignores, the run is interruptible
      signal(SIGTERM, SIG_DFL);
      std::freopen("/dev/null", "w", stdout);
      std::freopen((d + ".err").c_str(), "w", stderr);
      const std::string sphere = testing::model_path("sphere");
      execl(FABKIT_BINARY, "fabkit", "flexmold", "-q", sphere.c_str(), "--resolution", "20", "--patch-count", "4", "-o",
            (d + "/out").c_str(), static_cast<char*>(nullptr));
      _exit(127);
    }
    std::vector<std::string> names;
    for (int k = 0; k < 3000 && names.empty(); ++k) {  // the folder comes before any work
      names = temporary_outputs(d);
      if (names.empty()) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    ASSERT_EQ(names.size(), 1u) << "no temporary output folder appeared";
    seen = names[0];
    ASSERT_EQ(kill(pid, sig), 0);
    int status = 0;
    ASSERT_EQ(waitpid(pid, &status, 0), pid);
    // It ends by the signal itself (so a shell loop stops too), after cleaning up.
    ASSERT_TRUE(WIFSIGNALED(status)) << "exited with " << WEXITSTATUS(status) << ": " << slurp(d + ".err");
    EXPECT_EQ(WTERMSIG(status), sig);
    EXPECT_TRUE(fs::is_empty(d)) << "left behind: " << (fs::is_empty(d) ? "" : temporary_outputs(d)[0]);
    EXPECT_NE(slurp(d + ".err").find("interrupted"), std::string::npos) << slurp(d + ".err");
  }
  // ".out.tmp-PID-HOST-XXXXXX": the same host's stale folders are made with other process ids.
  const size_t pid_at = seen.find(".tmp-") + 5, host_at = seen.find('-', pid_at);
  ASSERT_NE(host_at, std::string::npos) << seen;
  const std::string host = seen.substr(host_at, seen.rfind('-') - host_at + 1);  // "-HOST-"
  const pid_t gone = fork();
  if (gone == 0) _exit(0);
  ASSERT_EQ(waitpid(gone, nullptr, 0), gone);  // a process id that no longer runs
  const std::string stale = d + "/.old.tmp-" + std::to_string(gone) + host + "abcdef";
  const std::string live = d + "/.busy.tmp-" + std::to_string(getpid()) + host + "ghijkl";
  for (const std::string& folder : {stale, live}) {
    fs::create_directories(folder + "/sheets");
    write_file(folder + "/report.json", "{}");
  }
  const RunResult r = run("demo -q -o " + d + "/demo");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_TRUE(fs::exists(live + "/report.json"));
  EXPECT_TRUE(fs::exists(d + "/demo/report.json"));
}

TEST(Cli, UnwritableOutputIsAnInputError) {
  const std::string model = testing::model_path("sphere");
  const RunResult r = run("repair -q " + model + " -o /nonexistent-folder/out.off");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(count_lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("/nonexistent-folder/out.off"), std::string::npos) << r.err;
  const RunResult under_file = run("repair " + model + " -o /etc/passwd/out");
  EXPECT_EQ(under_file.code, 2) << under_file.err;
}

TEST(Cli, UsageErrorsExitWithCode2) {
  EXPECT_EQ(run("").code, 2);
  EXPECT_EQ(run("info").code, 2);
  EXPECT_EQ(run("info --no-such-flag x.off").code, 2);
  EXPECT_EQ(run("frobnicate").code, 2);
  EXPECT_EQ(run("info " + testing::model_path("sphere") + " --size 3parsecs").code, 2);
  EXPECT_EQ(run("--help").code, 0);
}

TEST(Cli, InfoJsonReportsTheBunny) {
  const RunResult r = run("info " + testing::model_path("bunny00") + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"vertices", "faces", "components", "boundary_loops", "non_manifold_edges",
                          "degenerate_faces", "self_intersections", "genus", "watertight", "volume", "bbox"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["vertices"], 37706);
  EXPECT_EQ(j["faces"], 75408);
  EXPECT_EQ(j["genus"], 0);
  EXPECT_EQ(j["watertight"], true);
  EXPECT_EQ(j["self_intersections"], 0);
  EXPECT_EQ(j["report"]["input"]["sha256"].get<std::string>().size(), 64u);
}

TEST(Cli, InfoSizeRescalesToMillimetres) {
  const RunResult r = run("info " + testing::model_path("knot1") + " --json --size 40cm");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["genus"], 1);
  const auto& mn = j["bbox"]["min"];
  const auto& mx = j["bbox"]["max"];
  double largest = 0;
  for (int k = 0; k < 3; ++k) largest = std::max(largest, mx[k].get<double>() - mn[k].get<double>());
  EXPECT_NEAR(largest, 400.0, 1e-6);
}

TEST(Cli, RepairWritesAFolderWithAReport) {
  const std::string d = testing::temp_dir();
  const RunResult r = run("repair " + testing::model_path("head") + " -o " + d + "/head -q");
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* f : {"repaired.off", "preview.glb", "report.json"}) EXPECT_TRUE(fs::exists(d + "/head/" + f)) << f;
  const auto report = nlohmann::json::parse(slurp(d + "/head/report.json"));
  EXPECT_EQ(report["results"]["after"]["watertight"], true);
  EXPECT_EQ(report["command"], "repair");
  // The preview, read by tinygltf: the repaired mesh, every face of it.
  const testing::Glb glb = testing::read_glb(d + "/head/preview.glb");
  ASSERT_TRUE(glb.loaded) << glb.error;
  ASSERT_EQ(glb.nodes.size(), 1u);
  EXPECT_EQ(glb.nodes[0].name, "repaired");
  EXPECT_EQ(glb.nodes[0].triangles, report["results"]["after"]["faces"].get<int>());
  const RunResult again = run("info " + d + "/head/repaired.off --json");
  ASSERT_EQ(again.code, 0);
  EXPECT_EQ(nlohmann::json::parse(again.out)["watertight"], true);
}

TEST(Cli, DemoRunsOnTheBundledShape) {
  const std::string d = testing::temp_dir();
  const RunResult r = run("demo -o " + d + "/demo -q");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("genus 2"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(d + "/demo/report.json"));
}

}  // namespace
}  // namespace fabkit

namespace fabkit {
namespace {

TEST(Cli, TextureEnumerateReportsEveryStage) {
  const std::string d = testing::temp_dir();
  const RunResult r = run("texture enumerate -q -o " + d + "/enum");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto report = nlohmann::json::parse(slurp(d + "/enum/report.json"));
  const auto& stages = report["results"]["stats"]["stages"];
  ASSERT_EQ(stages.size(), 5u);
  const int expected[] = {155245, 17049, 16743, 9931, 1205};  // the thesis authors' enumerator
  for (int i = 0; i < 5; ++i) EXPECT_EQ(stages[i]["count"], expected[i]) << stages[i]["filter"];
  EXPECT_FALSE(fs::exists(d + "/enum/wires"));
  EXPECT_EQ(run("texture enumerate -q -o /nonexistent-folder/x").code, 2);
}

}  // namespace
}  // namespace fabkit

namespace fabkit {
namespace {

// One voxel split into 6 tets around its diagonal, as a Gmsh 2.2 file written here by hand.
std::string kuhn_cube_msh(bool break_periodicity) {
  std::string s = "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n8\n";
  for (int v = 0; v < 8; ++v) {
    double x = v & 1, y = (v >> 1) & 1, z = (v >> 2) & 1;
    if (break_periodicity && v == 7) x = 0.9;
    s += std::to_string(v + 1) + " " + std::to_string(2 * x) + " " + std::to_string(2 * y) + " " + std::to_string(2 * z) + "\n";
  }
  s += "$EndNodes\n$Elements\n6\n";
  const int orders[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  for (int t = 0; t < 6; ++t) {
    int c = 0;
    s += std::to_string(t + 1) + " 4 2 0 1 1";
    for (int step = 0; step < 3; ++step) {
      c |= 1 << orders[t][step];
      s += " " + std::to_string(c + 1);
    }
    s += "\n";
  }
  return s + "$EndElements\n";
}

TEST(Cli, TextureHomogenizeReadsAGmshCellMadeElsewhere) {
  const std::string d = testing::temp_dir();
  write_file(d + "/cube.msh", kuhn_cube_msh(false));
  const RunResult r = run("texture homogenize -q " + d + "/cube.msh -o " + d + "/h --E 0.2GPa --nu 0.3");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto stats = nlohmann::json::parse(slurp(d + "/h/report.json"))["results"]["stats"];
  // A full cell is the base material itself: E, nu and G = E / (2 (1 + nu)) on every axis.
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(stats["E"][a].get<double>(), 200.0, 1e-8);
    EXPECT_NEAR(stats["nu"][a].get<double>(), 0.3, 1e-10);
    EXPECT_NEAR(stats["G"][a].get<double>(), 200.0 / 2.6, 1e-8);
  }
  EXPECT_NEAR(stats["volume_fraction"].get<double>(), 1.0, 1e-12);
  EXPECT_NEAR(stats["anisotropy"].get<double>(), 1.0, 1e-9);
  write_file(d + "/broken.msh", kuhn_cube_msh(true));
  const RunResult bad = run("texture homogenize -q " + d + "/broken.msh -o " + d + "/b");
  EXPECT_EQ(bad.code, 2) << bad.err;
  EXPECT_EQ(count_lines(bad.err), 1) << bad.err;
  EXPECT_NE(bad.err.find("broken.msh"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(d + "/b"));
}

}  // namespace
}  // namespace fabkit

namespace fabkit {
namespace {

std::string pattern_path(const std::string& name) {
  return std::string(FABKIT_TEST_DATA_DIR) + "/patterns/" + name;
}


// The simple cubic "cross" (bars from the cell centre to the face centres) as a .wire, [−0.5, 0.5]³.
const char* kCrossWire =
    "# simple cubic cross\nv 0 0 0\nv 0.5 0 0\nv -0.5 0 0\nv 0 0.5 0\nv 0 -0.5 0\nv 0 0 0.5\nv 0 0 -0.5\n"
    "l 1 2\nl 1 3\nl 1 4\nl 1 5\nl 1 6\nl 1 7\n";

TEST(Cli, TextureTileWritesAClosedPrintableBlock) {
  const std::string d = testing::temp_dir();
  const RunResult r = run("texture tile " + pattern_path("cross.json") +
                          " --cells 3x2x1 --cell-size 4mm --resolution 12 -o " + d + "/tile");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("wrote"), std::string::npos) << r.err;
  for (const char* f : {"tile.stl", "tile.3mf", "preview.glb", "cell.msh", "report.json"})
    EXPECT_GT(fs::file_size(d + "/tile/" + f), 100u) << f;
  EXPECT_EQ(slurp(d + "/tile/tile.3mf").substr(0, 2), "PK");  // a zip container
  const auto report = nlohmann::json::parse(slurp(d + "/tile/report.json"));
  const testing::Glb glb = testing::read_glb(d + "/tile/preview.glb");
  ASSERT_TRUE(glb.loaded) << glb.error;
  ASSERT_NE(glb.node("tile"), nullptr);
  EXPECT_EQ(glb.node("tile")->triangles, report["results"]["stats"]["surface"]["faces"].get<int>());
  EXPECT_EQ(report["command"], "texture tile");
  std::vector<std::string> stages;
  for (const auto& s : report["stages"]) stages.push_back(s["name"]);
  EXPECT_EQ(stages, (std::vector<std::string>{"read", "mesh", "tile", "write"}));
  const auto& stats = report["results"]["stats"];
  EXPECT_EQ(stats["cells"], nlohmann::json({3, 2, 1}));
  EXPECT_DOUBLE_EQ(stats["cell_size_mm"].get<double>(), 4.0);
  EXPECT_EQ(stats["block_size_mm"], nlohmann::json({12.0, 8.0, 4.0}));
  EXPECT_EQ(stats["resolution"], 12);
  const auto& cell = stats["cell"];
  EXPECT_GT(cell["tets"].get<int>(), 0);
  const double vf = cell["volume_fraction"].get<double>();
  EXPECT_GT(vf, 0.05);
  EXPECT_LT(vf, 0.12);
  EXPECT_GT(cell["min_dihedral_deg"].get<double>(), 0.0);
  EXPECT_LT(cell["max_dihedral_deg"].get<double>(), 180.0);
  EXPECT_TRUE(cell.contains("snapped_vertices"));
  const auto& surface = stats["surface"];
  EXPECT_EQ(surface["closed"], true);
  EXPECT_EQ(surface["manifold"], true);
  EXPECT_NEAR(surface["volume_mm3"].get<double>(), vf * 12.0 * 8.0 * 4.0, 1e-9 * 384.0);
  // The STL read back by fabkit's own reader: one closed, self-intersection-free solid.
  const RunResult info = run("info " + d + "/tile/tile.stl --json");
  ASSERT_EQ(info.code, 0) << info.err;
  const auto j = nlohmann::json::parse(info.out);
  EXPECT_EQ(j["watertight"], true);
  EXPECT_EQ(j["self_intersections"], 0);
  EXPECT_EQ(j["components"], 1);
  EXPECT_EQ(j["faces"], surface["faces"]);
  EXPECT_NEAR(j["volume"].get<double>(), surface["volume_mm3"].get<double>(), 1e-4 * 384.0);
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(j["bbox"]["max"][k].get<double>() - j["bbox"]["min"][k].get<double>(),
                stats["block_size_mm"][k].get<double>(), 1e-5);
}

TEST(Cli, TextureTileReadsAWireWithAThickness) {
  const std::string d = testing::temp_dir();
  write_file(d + "/cross.wire", kCrossWire);
  // The same geometry as cross.json (1 mm bars in a 5 mm cell).
  const RunResult w = run("texture tile -q " + d +
                          "/cross.wire --thickness 1mm --cells 1x1x1 --resolution 12 -o " + d + "/w");
  ASSERT_EQ(w.code, 0) << w.err;
  const RunResult p =
      run("texture tile -q " + pattern_path("cross.json") + " --cells 1x1x1 --resolution 12 -o " + d + "/p");
  ASSERT_EQ(p.code, 0) << p.err;
  const auto sw = stats_of(d + "/w"), sp = stats_of(d + "/p");
  EXPECT_DOUBLE_EQ(sw["cell_size_mm"].get<double>(), 5.0);
  EXPECT_EQ(sw["cell"]["tets"], sp["cell"]["tets"]);
  EXPECT_NEAR(sw["cell"]["volume_fraction"].get<double>(), sp["cell"]["volume_fraction"].get<double>(),
              1e-12);
  EXPECT_EQ(sw["surface"]["closed"], true);
  EXPECT_EQ(sw["surface"]["manifold"], true);
}

TEST(Cli, TextureHomogenizeMeshesAPattern) {
  const std::string d = testing::temp_dir();
  const std::string cross = pattern_path("cross.json");
  const RunResult r = run("texture homogenize -q " + cross + " --resolution 12 -o " + d + "/h");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto stats = stats_of(d + "/h");
  for (const char* key :
       {"C", "S", "E", "nu", "G", "anisotropy", "volume_fraction", "tets", "dofs", "seconds", "cell"})
    EXPECT_TRUE(stats.contains(key)) << key;
  for (const char* key : {"setup", "factor", "solve", "mesh"})
    EXPECT_TRUE(stats["seconds"].contains(key)) << key;
  const auto& C = stats["C"];
  const double c11 = C[0][0].get<double>();
  ASSERT_GT(c11, 0.0);
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j)
      EXPECT_NEAR(C[i][j].get<double>(), C[j][i].get<double>(), 1e-9 * c11) << i << j;
  // Cubic: C11 = C22 = C33, C12 = C23 = C13, C44 = C55 = C66, no coupling of normal and shear.
  for (int a = 1; a < 3; ++a) {
    EXPECT_NEAR(C[a][a].get<double>(), c11, 1e-6 * c11);
    EXPECT_NEAR(C[3 + a][3 + a].get<double>(), C[3][3].get<double>(), 1e-6 * c11);
  }
  EXPECT_NEAR(C[1][2].get<double>(), C[0][1].get<double>(), 1e-6 * c11);
  EXPECT_NEAR(C[0][2].get<double>(), C[0][1].get<double>(), 1e-6 * c11);
  for (int i = 0; i < 3; ++i)
    for (int j = 3; j < 6; ++j) EXPECT_NEAR(C[i][j].get<double>(), 0.0, 1e-6 * c11) << i << j;
  EXPECT_EQ(stats["tets"], stats["cell"]["tets"]);
  // The tile of the same pattern at the same resolution has the same cell.
  const RunResult t = run("texture tile -q " + cross + " --cells 1x1x1 --resolution 12 -o " + d + "/t");
  ASSERT_EQ(t.code, 0) << t.err;
  const auto tile = stats_of(d + "/t");
  EXPECT_NEAR(stats["volume_fraction"].get<double>(), tile["cell"]["volume_fraction"].get<double>(), 1e-12);
  // Re-homogenizing the tile's cell.msh with the general solver gives the same tensor.
  const RunResult m = run("texture homogenize -q " + d + "/t/cell.msh -o " + d + "/m");
  ASSERT_EQ(m.code, 0) << m.err;
  const auto msh = stats_of(d + "/m");
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j)
      EXPECT_NEAR(msh["C"][i][j].get<double>(), C[i][j].get<double>(), 1e-6 * c11) << i << j;
  EXPECT_FALSE(msh.contains("cell"));
  // Geometry scales with --cell-size, so C^H does not change.
  const RunResult big =
      run("texture homogenize -q " + cross + " --resolution 12 --cell-size 10mm -o " + d + "/big");
  ASSERT_EQ(big.code, 0) << big.err;
  EXPECT_NEAR(stats_of(d + "/big")["C"][0][0].get<double>(), c11, 1e-9 * c11);
}

// Bad texture input: exit 2, one line naming the problem, no output folder.
void expect_texture_rejected(const std::string& args, const std::string& expect_in_message) {
  expect_refused("texture " + args, 2, expect_in_message);
}

// A valid cell that cannot be printed under the constraints: no feasible result, exit 3.
void expect_texture_unprintable(const std::string& args, const std::string& expect_in_message) {
  expect_refused("texture " + args, 3, expect_in_message);
}

TEST(Cli, TextureBadInputsExitWithCode2AndUnprintableCellsWith3) {
  const std::string d = testing::temp_dir();
  const std::string cross = pattern_path("cross.json");
  for (const std::string cmd : {"tile", "homogenize"}) {
    const std::string c = cmd + " ";
    expect_texture_rejected(c + pattern_path("malformed.json"), "malformed.json: line 5: malformed JSON");
    expect_texture_rejected(c + pattern_path("unknown_node.json"), "unknown node 'Q7'");
    expect_texture_rejected(c + pattern_path("too_thick.json"),
                            "too_thick.json: V1.thickness_mm = 3 is outside");
    // 1 mm bars at 5 mm are 0.2 mm bars at 1 mm, below the 0.3 mm d_min.
    expect_texture_unprintable(c + cross + " --cell-size 1mm", "cross.json: node orbit V0: thickness 0.2 mm");
    expect_texture_unprintable(c + cross + " --d-min 1.5mm", "below d_min 1.5 mm");
    // Plus signs on the cell faces that do not reach the edges: one piece per face pair.
    expect_texture_unprintable(c + pattern_path("disconnected.json") + " --resolution 12",
                            "disconnected.json: geometry is disconnected: the material is 3 separate pieces");
    // A star around each cell centre that never reaches the neighbours: one piece per cell.
    expect_texture_unprintable(c + pattern_path("floating.json") + " --resolution 12",
                            "floating.json: geometry is disconnected: the material of neighbouring cells does not "
                            "connect (floating pieces)");
    // Thick bars close the cell faces around the empty centre.
    expect_texture_unprintable(c + pattern_path("closed_cage.json") + " --resolution 12",
                            "closed_cage.json: encloses 1 void(s)");
    expect_texture_rejected(c + pattern_path("self_intersecting.json"),
                            "self_intersecting.json: edges V0-V2 and V1-E1 intersect");
    expect_texture_rejected(c + pattern_path("missing.json"), "missing.json");
    expect_texture_rejected(c + cross + " --resolution 7", "--resolution");
    expect_texture_rejected(c + cross + " --thickness 1mm", "--thickness: only for .wire");
    expect_texture_rejected(c + cross + " --cell-size 3parsecs", "--cell-size");
  }
  write_file(d + "/noedges.wire", "v 0 0 0\nv 0.5 0 0\n");
  expect_texture_rejected("tile " + d + "/noedges.wire", "noedges.wire: no edges");
  expect_texture_rejected("homogenize " + d + "/noedges.wire", "noedges.wire: no edges");
  write_file(d + "/cross.wire", kCrossWire);
  expect_texture_unprintable("tile " + d + "/cross.wire --thickness 0.2mm",
                          "cross.wire: every node orbit: thickness 0.2 mm");
  for (const std::string cells : {"3x0x1", "abc", "3x3", "51x1x1", "3x3x1x", "-1x2x2"})
    expect_texture_rejected("tile " + cross + " --cells " + cells, "--cells: expected AxBxC");
  // tile takes patterns only; the mesh options are for patterns only (the .msh rejection for
  // mismatched opposite faces is TextureHomogenizeReadsAGmshCellMadeElsewhere).
  write_file(d + "/cube.msh", kuhn_cube_msh(false));
  expect_texture_rejected("tile " + d + "/cube.msh", "cube.msh: texture tile needs a pattern");
  expect_texture_rejected("homogenize " + d + "/cube.msh --resolution 12", "only for pattern");
}

}  // namespace
TEST(Cli, JoineryWaffleOnHandWritesSheetsAssemblyAndPreview) {
  const std::string out = testing::temp_dir() + "/hand";
  const RunResult r = run("joinery " + testing::model_path("hand") + " --method waffle -q -o " + out);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto report = nlohmann::json::parse(slurp(out + "/report.json"));
  const auto& stats = report["results"]["stats"];
  EXPECT_TRUE(stats["connected"].get<bool>());
  EXPECT_TRUE(stats["acyclic"].get<bool>());
  EXPECT_GE(stats["slices"].get<int>(), 10);
  EXPECT_GE(stats["joints"].get<int>(), stats["slices"].get<int>() - 1);  // a connected slice graph
  EXPECT_LE(stats["unlabelled_slits"].get<int>(), 2);  // measured 2: a slice slid at 30°, its 13 slits widened
  EXPECT_EQ(stats["pieces_without_joint"].get<int>(), 0);
  const int sheets = stats["sheets"].get<int>();
  ASSERT_GE(sheets, 1);
  for (int k = 1; k <= sheets; ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "/sheets/sheet-%02d", k);
    const std::string svg = slurp(out + name + ".svg");
    EXPECT_NE(svg.find("width=\"600mm\""), std::string::npos);
    EXPECT_NE(svg.find("id=\"cut\""), std::string::npos);
    EXPECT_NE(slurp(out + name + ".dxf").find("CUT"), std::string::npos);
  }
  const auto assembly = nlohmann::json::parse(slurp(out + "/assembly.json"));
  EXPECT_EQ(static_cast<int>(assembly["steps"].size()), stats["pieces"].get<int>());
  // The sweep check finds the baseline's known flaw: crossings shorter than 2τ get no slit and
  // multi-part sections jam. Reordering, reorienting and clearance cuts (as for the field method)
  // leave 2 of 25 on hand (6 of 24 with the plain vertical insertions). Guard against worse.
  EXPECT_LE(stats["blocked_insertions"].get<int>(), 2);
  EXPECT_EQ(stats["pieces_cut_apart_by_slits"].get<int>(), 0);
  EXPECT_GE(stats["min_slit_margin_mm"].get<double>(), 0.0);  // report.json promises ≥ 0
  EXPECT_TRUE(fs::exists(out + "/assembly.html"));
  // Every joint appears as a mate on both of its pieces; pieces plug only onto earlier steps.
  int mates = 0;
  for (const auto& step : assembly["steps"]) {
    mates += static_cast<int>(step["mates"].size());
    for (const auto& onto : step["plugs_onto"]) EXPECT_LT(onto.get<int>(), step["step"].get<int>());
  }
  EXPECT_EQ(mates, 2 * stats["joints"].get<int>());
  // structure.glb, read by tinygltf: the input (hand, clean, so as read) and each piece's outline
  // on both faces of its plate (two strips per ring, at least one ring per piece).
  const testing::Glb glb = testing::read_glb(out + "/structure.glb");
  ASSERT_TRUE(glb.loaded) << glb.error;
  const RunResult info = run("info --json --no-self-intersections " + testing::model_path("hand"));
  ASSERT_EQ(info.code, 0) << info.err;
  ASSERT_NE(glb.node("input"), nullptr);
  EXPECT_EQ(glb.node("input")->triangles, nlohmann::json::parse(info.out)["faces"].get<int>());
  int outlines = 0;
  for (const testing::GlbNode& n : glb.nodes) {
    if (n.name == "input") continue;
    ++outlines;
    EXPECT_GE(n.line_strips, 2) << n.name;
    EXPECT_EQ(n.line_strips % 2, 0) << n.name;
  }
  EXPECT_EQ(outlines, stats["pieces"].get<int>());
}

TEST(Cli, JoineryFieldOnHandGivesAnAcyclicConnectedAssembly) {
  const std::string out = testing::temp_dir() + "/hand";
  const RunResult r = run("joinery " + testing::model_path("hand") + " -q -o " + out);  // --method field
  ASSERT_EQ(r.code, 0) << r.err;
  const auto report = nlohmann::json::parse(slurp(out + "/report.json"));
  const auto& stats = report["results"]["stats"];
  EXPECT_EQ(stats["method"], "field");
  EXPECT_TRUE(stats["connected"].get<bool>());
  EXPECT_EQ(stats["double_intersections_left"].get<int>(), 0);
  EXPECT_EQ(stats["improper_intersections_left"].get<int>(), 0);
  EXPECT_GE(stats["slices"].get<int>(), 10);
  EXPECT_GE(stats["perfect_fits_after"].get<int>(), stats["perfect_fits_before"].get<int>());
  EXPECT_LE(stats["unlabelled_slits"].get<int>(), 2);  // slits carry their mate's step (2 tiny ones may not)
  // The assembly order is valid: every slice plugs only onto slices placed before it, and each
  // step lists the parts that exist on the sheets.
  const auto assembly = nlohmann::json::parse(slurp(out + "/assembly.json"));
  int previous = 0;
  for (const auto& step : assembly["steps"]) {
    const int k = step["step"].get<int>();
    EXPECT_EQ(k, previous + 1);
    previous = k;
    for (const auto& onto : step["plugs_onto"]) EXPECT_LT(onto.get<int>(), k);
  }
  EXPECT_EQ(previous, stats["pieces"].get<int>());
  // Targets on hand at defaults (set from thesis Table 3.1, which reaches 82/123 and 0 over 45°).
  const double pieces = stats["pieces"].get<double>();
  EXPECT_GE(stats["perfect_fits_after"].get<int>(), 0.6 * pieces);
  EXPECT_LE(stats["divergence_over_45_after"].get<int>(), 0.03 * pieces);
  // Zero blocked insertions: every piece slides in free of the standing ones (the sweep of
  // insertion.h), after reordering, reorienting or clearance cuts; nothing listed as blocked.
  EXPECT_EQ(stats["blocked_insertions"].get<int>(), 0);
  EXPECT_EQ(stats["collisions"].get<int>(), 0);
  EXPECT_TRUE(report["results"]["blocked"].empty());
  EXPECT_TRUE(report["results"]["collisions"].empty());
  EXPECT_EQ(stats["pieces_without_joint"].get<int>(), 0);
  EXPECT_EQ(stats["pieces_cut_apart_by_slits"].get<int>(), 0);
  EXPECT_GE(stats["min_slit_margin_mm"].get<double>(), 0.0);  // report.json promises ≥ 0
  EXPECT_GT(stats["isoperimetric_number"].get<double>(), 0.0);
  EXPECT_TRUE(fs::exists(out + "/assembly.html"));
  EXPECT_TRUE(fs::exists(out + "/sheets/sheet-01.svg"));
  EXPECT_TRUE(fs::exists(out + "/sheets/sheet-01.dxf"));
}

TEST(Cli, JoineryBadInputsExitWithCode2AndNoOutput) {
  const auto rejected = [](const std::string& args, const std::string& expect) {
    expect_refused("joinery " + args, 2, expect);
  };
  const std::string hand = testing::model_path("hand");
  // Several components are refused.
  const std::string two = testing::temp_dir() + "/two.off";
  write_file(two, kTwoTetrahedraOff);
  rejected(two + " --repair off", "two.off: 2 separate components");
  rejected(hand + " --sheet 80x80mm", "does not fit the 80 x 80 mm sheet");
  rejected(hand + " --radius 0.0005", "--radius");
  rejected(hand + " --kerf 4mm", "--kerf");
  rejected(hand + " --sheet 600by400", "--sheet");
  rejected(hand + " --method voronoi", "--method");
  rejected(hand + " --depth 2mm", "--depth");
  rejected(testing::model_path("lion") + " --repair off", "--repair auto");
}

}  // namespace fabkit

namespace fabkit {
namespace {

// The outputs of `fabkit flexmold` are checked with parsers written here, not fabkit's readers.

using Point = std::array<double, 3>;

double signed_tet_volume(const Point& a, const Point& b, const Point& c) {  // of (0, a, b, c)
  return (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) +
          a[2] * (b[0] * c[1] - b[1] * c[0])) /
         6.0;
}

double triangle_area(const Point& a, const Point& b, const Point& c) {
  const Point u{b[0] - a[0], b[1] - a[1], b[2] - a[2]}, v{c[0] - a[0], c[1] - a[1], c[2] - a[2]};
  const Point n{u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
  return 0.5 * std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
}

// Volume and area of a closed OFF mesh uniformly scaled so that its largest bounding-box extent is
// size_mm (divergence theorem over the faces, fan-triangulated).
std::pair<double, double> scaled_off_volume_and_area(const std::string& path, double size_mm) {
  std::istringstream in(slurp(path));
  std::string magic;
  int nv = 0, nf = 0, ne = 0;
  in >> magic >> nv >> nf >> ne;
  EXPECT_EQ(magic, "OFF") << path;
  std::vector<Point> p(nv);
  Point lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (Point& q : p)
    for (int k = 0; k < 3; ++k) {
      in >> q[k];
      lo[k] = std::min(lo[k], q[k]);
      hi[k] = std::max(hi[k], q[k]);
    }
  const double s = size_mm / std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]});
  double volume = 0, area = 0;
  for (int f = 0; f < nf; ++f) {
    int n = 0;
    in >> n;
    std::vector<int> v(n);
    for (int& i : v) in >> i;
    for (int i = 1; i + 1 < n; ++i) {
      volume += signed_tet_volume(p[v[0]], p[v[i]], p[v[i + 1]]);
      area += triangle_area(p[v[0]], p[v[i]], p[v[i + 1]]);
    }
  }
  EXPECT_TRUE(in) << path << ": truncated OFF";
  return {volume * s * s * s, area * s * s};
}

// A binary STL with its corners welded where their float coordinates are identical.
struct WeldedStl {
  std::vector<Point> points;
  std::vector<std::array<int, 3>> triangles;
};

WeldedStl read_binary_stl(const std::string& path) {
  const std::string bytes = slurp(path);
  WeldedStl stl;
  std::uint32_t n = 0;
  if (bytes.size() >= 84) std::memcpy(&n, bytes.data() + 80, 4);
  if (bytes.size() < 84 || bytes.size() != 84 + 50 * static_cast<size_t>(n)) {
    ADD_FAILURE() << path << ": " << bytes.size() << " bytes is not a binary STL of " << n << " triangles";
    return stl;
  }
  std::map<std::array<float, 3>, int> index;
  for (size_t t = 0; t < n; ++t) {
    std::array<int, 3> triangle{};
    for (int c = 0; c < 3; ++c) {
      std::array<float, 3> q;
      std::memcpy(q.data(), bytes.data() + 84 + 50 * t + 12 * (c + 1), 12);  // after the normal
      const auto [it, added] = index.emplace(q, static_cast<int>(stl.points.size()));
      if (added) stl.points.push_back({q[0], q[1], q[2]});
      triangle[c] = it->second;
    }
    stl.triangles.push_back(triangle);
  }
  return stl;
}

// mold.stl is one closed, manifold, consistently oriented surface: no triangle with two equal
// corners, every directed edge exactly once and its reverse too (so every edge has exactly two
// triangles); returns its volume (mm³).
double expect_closed_manifold(const WeldedStl& stl, const std::string& what) {
  std::map<std::pair<int, int>, int> directed;
  int degenerate = 0;
  double volume = 0;
  for (const auto& t : stl.triangles) {
    if (t[0] == t[1] || t[1] == t[2] || t[2] == t[0]) ++degenerate;
    for (int k = 0; k < 3; ++k) ++directed[{t[k], t[(k + 1) % 3]}];
    volume += signed_tet_volume(stl.points[t[0]], stl.points[t[1]], stl.points[t[2]]);
  }
  int not_two = 0;  // undirected edges not shared by exactly one triangle on each side
  for (const auto& [e, count] : directed) {
    const auto reverse = directed.find({e.second, e.first});
    if (count != 1 || reverse == directed.end() || reverse->second != 1) ++not_two;
  }
  EXPECT_GT(stl.triangles.size(), 0u) << what;
  EXPECT_EQ(degenerate, 0) << what << ": triangles with two corners at the same point";
  EXPECT_EQ(not_two, 0) << what << ": directed edges without exactly one opposite partner";
  return volume;
}

// cuts.obj: `v x y z` and `l i j ..` lines (1-based, in range); returns the polylines' total length.
double expect_obj_polylines(const std::string& path, int* polylines) {
  std::istringstream in(slurp(path));
  std::vector<Point> v;
  double length = 0;
  *polylines = 0;
  for (std::string line; std::getline(in, line);) {
    std::istringstream fields(line);
    std::string tag;
    if (!(fields >> tag) || tag[0] == '#') continue;
    if (tag == "v") {
      Point p;
      EXPECT_TRUE(fields >> p[0] >> p[1] >> p[2]) << path << ": " << line;
      v.push_back(p);
    } else if (tag == "l") {
      std::vector<int> ids;
      for (int i; fields >> i;) ids.push_back(i - 1);
      EXPECT_GE(ids.size(), 2u) << path << ": " << line;
      for (size_t k = 0; k < ids.size(); ++k) {
        if (ids[k] < 0 || ids[k] >= static_cast<int>(v.size())) {
          ADD_FAILURE() << path << ": index out of range: " << line;
          return length;
        }
        if (k > 0) {
          const Point &a = v[ids[k - 1]], &b = v[ids[k]];
          length += std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                              (a[2] - b[2]) * (a[2] - b[2]));
        }
      }
      ++*polylines;
    } else {
      ADD_FAILURE() << path << ": unexpected line: " << line;
    }
  }
  return length;
}

TEST(Cli, FlexmoldOnASphereWritesAClosedMoldAndACompleteReport) {
  const std::string out = testing::temp_dir() + "/mold";
  const std::string sphere = testing::model_path("sphere");
  const double max_stretch = 1.5, thickness_mm = 2.5;
  // 6 initial patches: ~11 s in Release on a loaded 2-core machine (8 patches: ~18 s).
  const auto started = std::chrono::steady_clock::now();
  const RunResult r = run("flexmold " + sphere +
                          " --resolution 20 --patch-count 6 --max-stretch 1.5 --thickness 2.5mm -o " + out);
  const double wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("wrote"), std::string::npos) << r.err;
  for (const char* f : {"mold.stl", "mold.3mf", "cuts.obj", "preview.glb", "report.json"})
    ASSERT_TRUE(fs::exists(out + "/" + f)) << f;
  EXPECT_EQ(slurp(out + "/mold.3mf").substr(0, 2), "PK");  // a zip container

  const auto report = nlohmann::json::parse(slurp(out + "/report.json"));
  EXPECT_EQ(report["command"], "flexmold");
  std::vector<std::string> stages;
  double stage_seconds = 0.0;
  for (const auto& s : report["stages"]) {
    stages.push_back(s["name"]);
    stage_seconds += s["seconds"].get<double>();
  }
  EXPECT_EQ(stages, (std::vector<std::string>{"read", "validate", "patches", "cuts", "mold", "write"}));
  // The stages run one after the other inside the run, which this test timed from outside.
  const double total_seconds = report["total_seconds"].get<double>();
  EXPECT_LE(stage_seconds, total_seconds + 1e-6);
  EXPECT_GT(stage_seconds, 0.5 * total_seconds);
  EXPECT_LE(total_seconds, wall_seconds);
  const auto& stats = report["results"]["stats"];
  for (const char* key :
       {"initial_patches", "merged_patches", "final_pieces", "cut_length_mm", "cut_length_over_diagonal",
        "max_stretch", "air_vents", "simulations", "simulations_aborted", "cast_volume_ml", "mold_volume_ml",
        "inner_surface_hausdorff_mm"})
    ASSERT_TRUE(stats.contains(key) && stats[key].is_number()) << key << " in " << stats;
  EXPECT_EQ(stats["initial_patches"].get<int>(), 6);
  EXPECT_LE(stats["merged_patches"].get<int>(), stats["initial_patches"].get<int>());
  EXPECT_EQ(stats["final_pieces"].get<int>(), 1);  // a sphere comes off in one piece (thesis Fig. 4.21)
  // Peeling stretches the shell; the last row of the cut history is the final layout.
  EXPECT_GT(stats["max_stretch"].get<double>(), 1.0 + 1e-6);
  EXPECT_LE(stats["max_stretch"].get<double>(), max_stretch);
  const auto& history = report["results"]["cut_history"];
  ASSERT_FALSE(history.empty());
  EXPECT_EQ(history.back()["max_stretch"].get<double>(), stats["max_stretch"].get<double>());
  EXPECT_EQ(history.back()["removals"].get<int>(), stats["removals"].get<int>());
  EXPECT_GE(stats["air_vents"].get<int>(), 1);  // the pour hole at least
  EXPECT_GE(stats["simulations"].get<int>(), stats["initial_patches"].get<int>());
  // The attempts' own counts add up to the total; the kept attempt is one of them.
  ASSERT_TRUE(stats.contains("simulations_all_attempts") && stats.contains("refinements")) << stats;
  int attempt_sims = 0;
  for (const auto& a : report["results"]["patch_attempts"]) attempt_sims += a["simulations"].get<int>();
  EXPECT_EQ(attempt_sims, stats["simulations_all_attempts"].get<int>());
  EXPECT_GE(attempt_sims, stats["simulations"].get<int>());
  EXPECT_LE(stats["inner_surface_hausdorff_mm"].get<double>(), 0.05);  // the cavity wall within 0.05 mm of the object
  // A closed sphere cannot be peeled off without a cut.
  const double cut_mm = stats["cut_length_mm"].get<double>();
  EXPECT_GT(cut_mm, 0.0);
  // sphere.off's bounding box is a cube, so the scaled diagonal is 100√3 mm.
  EXPECT_NEAR(stats["cut_length_over_diagonal"].get<double>(), cut_mm / (100.0 * std::sqrt(3.0)), 1e-9);

  // The cast is the input scaled to 100 mm.
  const auto [object_mm3, object_area_mm2] = scaled_off_volume_and_area(sphere, 100.0);
  EXPECT_NEAR(stats["cast_volume_ml"].get<double>() * 1000.0, object_mm3, 0.01 * object_mm3);

  const WeldedStl mold = read_binary_stl(out + "/mold.stl");
  const double mold_mm3 = expect_closed_manifold(mold, "mold.stl");
  const double reported_mm3 = stats["mold_volume_ml"].get<double>() * 1000.0;
  EXPECT_NEAR(mold_mm3, reported_mm3, 0.01 * reported_mm3);
  // A shell of the requested thickness around a convex object holds about area × thickness
  // (Steiner: more, by (1 + t/R + ..) ≈ 1.05 on a sphere of radius 50 mm; cuts and vents remove a little).
  EXPECT_GT(mold_mm3, 0.95 * object_area_mm2 * thickness_mm);
  EXPECT_LT(mold_mm3, 1.10 * object_area_mm2 * thickness_mm);

  int polylines = 0;
  const double obj_mm = expect_obj_polylines(out + "/cuts.obj", &polylines);
  EXPECT_GE(polylines, 1);
  // The polylines are projected from the simulation mesh onto the object: the same length, up to
  // that projection.
  EXPECT_NEAR(obj_mm, cut_mm, 0.02 * cut_mm);

  // preview.glb, read by tinygltf: the simulation mesh by piece and by stretch, every face
  // coloured, and one strip per cut polyline of cuts.obj.
  const testing::Glb glb = testing::read_glb(out + "/preview.glb");
  ASSERT_TRUE(glb.loaded) << glb.error;
  const int sim_faces = report["results"]["simulation_mesh"]["faces"].get<int>();
  for (const char* name : {"pieces", "max stretch"}) {
    ASSERT_NE(glb.node(name), nullptr) << name;
    EXPECT_EQ(glb.node(name)->triangles, sim_faces) << name;
    EXPECT_TRUE(glb.node(name)->has_colors) << name;
  }
  ASSERT_NE(glb.node("cuts"), nullptr);
  EXPECT_EQ(glb.node("cuts")->line_strips, polylines);
}

// With 4 initial patches the rounded boolean once held pairs of distinct vertices at one position
// near cut ends (STL welds them into non-manifold edges); the mold is now welded and checked.
TEST(Cli, FlexmoldMoldStlIsManifoldWithFourPatches) {
  const std::string out = testing::temp_dir() + "/mold";
  const RunResult r =
      run("flexmold -q " + testing::model_path("sphere") + " --resolution 20 --patch-count 4 -o " + out);
  ASSERT_EQ(r.code, 0) << r.err;
  const double mold_mm3 = expect_closed_manifold(read_binary_stl(out + "/mold.stl"), "mold.stl");
  const double reported_mm3 =
      nlohmann::json::parse(slurp(out + "/report.json"))["results"]["stats"]["mold_volume_ml"].get<double>() *
      1000.0;
  EXPECT_NEAR(mold_mm3, reported_mm3, 0.01 * reported_mm3);
}

// Two runs are two processes with different heap addresses (ASLR) and thread timings; the files
// they write are the same bytes (the report differs only in its timings).
TEST(Cli, FlexmoldSameInputSameFiles) {
  const std::string a = testing::temp_dir() + "/mold_a", b = testing::temp_dir() + "/mold_b";
  for (const std::string& out : {a, b}) {
    const RunResult r =
        run("flexmold -q " + testing::model_path("sphere") + " --resolution 20 --patch-count 4 -o " + out);
    ASSERT_EQ(r.code, 0) << r.err;
  }
  for (const char* file : {"mold.stl", "mold.3mf", "cuts.obj", "preview.glb"}) {
    const std::string first = slurp(a + "/" + file), second = slurp(b + "/" + file);
    EXPECT_FALSE(first.empty()) << file;
    EXPECT_TRUE(first == second) << file << " differs between two runs";
  }
}

TEST(Cli, FlexmoldWithFieldAlignedPatches) {
  const std::string out = testing::temp_dir() + "/mold";
  const RunResult r = run("flexmold -q " + testing::model_path("sphere") +
                          " --resolution 20 --patch-count 6 --patches field -o " + out);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto report = nlohmann::json::parse(slurp(out + "/report.json"));
  EXPECT_EQ(report["parameters"]["patches"], "field");
  const auto& stats = report["results"]["stats"];
  EXPECT_GE(stats["initial_patches"].get<int>(), 3);
  EXPECT_LE(stats["initial_patches"].get<int>(), 6);
  EXPECT_EQ(stats["final_pieces"].get<int>(), 1);
  EXPECT_LE(stats["max_stretch"].get<double>(), 1.5);
  expect_closed_manifold(read_binary_stl(out + "/mold.stl"), "mold.stl");
}

TEST(Cli, FlexmoldBadInputsExitWithCode2AndNoOutput) {
  const auto rejected = [](const std::string& args, const std::string& expect) {
    expect_refused("flexmold " + args, 2, expect);
  };
  const std::string sphere = testing::model_path("sphere");
  const std::string d = testing::temp_dir();
  // Broken meshes under --repair off (fabkit info: 1353 and 4 boundary edges).
  rejected(testing::model_path("elephant-with-holes") + " --repair off",
           "elephant-with-holes.off: mesh is not clean (1353 boundary edges");
  rejected(testing::model_path("cube-ouvert") + " --repair off",
           "cube-ouvert.off: mesh is not clean (4 boundary edges");
  // Several components, whether repair runs or not (clean, so repair keeps both).
  write_file(d + "/two.off", kTwoTetrahedraOff);
  rejected(d + "/two.off", "two.off: 2 separate components");
  rejected(d + "/two.off --repair off", "two.off: 2 separate components");
  rejected(sphere + " --thickness 0.5mm", "--thickness");
  rejected(sphere + " --thickness 30mm", "--thickness");
  rejected(sphere + " --thickness 3parsecs", "--thickness");
  rejected(sphere + " --gap 0mm", "--gap");
  rejected(sphere + " --gap 2.5mm", "--gap");  // = the default thickness
  rejected(sphere + " --gap 3mm --thickness 2mm", "--gap");
  rejected(sphere + " --max-stretch 1.0", "--max-stretch");
  rejected(sphere + " --resolution 5", "--resolution");
  rejected(sphere + " --repair maybe", "--repair");
  rejected(d + "/missing.off", "missing.off");
  write_file(d + "/notes.txt", "not a mesh\n");
  rejected(d + "/notes.txt", "notes.txt");
  write_file(d + "/garbage.off", "not a mesh\n");
  rejected(d + "/garbage.off", "garbage.off: line 1");
}

TEST(Cli, FlexmoldInfeasibleStretchLimitExitsWithCode3AndNoOutput) {
  // No initial patch of the sphere peels off with 0.01 % stretch (they reach ~1.007).
  expect_refused(
      "flexmold " + testing::model_path("sphere") + " --resolution 20 --patch-count 4 --max-stretch 1.0001",
      3, "sphere.off: even the initial patches cannot be peeled off under --max-stretch");
}

}  // namespace
}  // namespace fabkit

namespace fabkit {
namespace {

TEST(Cli, TextureFitRecoversAHomogenizedTarget) {
  // The target is the cross homogenized at 1 mm bars (its report.json as --C); the fit starts from
  // 1.3 mm bars and must find S^H within 0.5 % (thesis §5.5).
  const std::string d = testing::temp_dir();
  const RunResult h = run("texture homogenize -q " + pattern_path("cross.json") + " --resolution 12 -o " + d + "/h");
  ASSERT_EQ(h.code, 0) << h.err;
  std::string start = slurp(pattern_path("cross.json"));
  const auto at = start.find("\"default_thickness_mm\": 1.0");
  ASSERT_NE(at, std::string::npos);
  start.replace(at, 27, "\"default_thickness_mm\": 1.3");
  write_file(d + "/start.json", start);
  const RunResult r = run("texture fit -q " + d + "/start.json --C " + d + "/h/report.json --resolution 12 -o " + d + "/f");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto stats = stats_of(d + "/f");
  EXPECT_LT(stats["relative_error"].get<double>(), 0.005);
  EXPECT_TRUE(stats["reached"].get<bool>());
  EXPECT_GE(stats["iterations"].get<int>(), 1);
  EXPECT_EQ(stats["J"].size(), stats["path"].size());
  EXPECT_LT(stats["J"].back().get<double>(), stats["J"].front().get<double>());
  for (const char* key : {"E", "nu", "G", "anisotropy", "seconds", "gradient_evaluations"})
    EXPECT_TRUE(stats.contains(key)) << key;
  // The fitted pattern is a pattern file again, and homogenizes to the reported tensor.
  const RunResult again = run("texture homogenize -q " + d + "/f/pattern.json --resolution 12 -o " + d + "/h2");
  ASSERT_EQ(again.code, 0) << again.err;
  EXPECT_NEAR(stats_of(d + "/h2")["E"][0].get<double>(), stats["E"].get<double>(), 1e-6 * stats["E"].get<double>());
  EXPECT_EQ(slurp(d + "/f/convergence.svg").rfind("<svg", 0), 0u);
}

TEST(Cli, TextureFitSaysWhenATargetIsOutOfReach) {
  // Stiffer than the base material itself: exit 3, with the closest point reached in the report.
  const std::string d = testing::temp_dir();
  const RunResult r = run("texture fit -q " + pattern_path("cross.json") +
                          " --E 400MPa --nu 0.3 --resolution 12 --max-iterations 3 -o " + d + "/f");
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_EQ(count_lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("cross.json"), std::string::npos) << r.err;
  const auto stats = stats_of(d + "/f");
  EXPECT_FALSE(stats["reached"].get<bool>());
  EXPECT_GT(stats["relative_error"].get<double>(), 0.02);
  // Why steps were refused, by kind (numbers as '#'), adding up to the rejected steps: pushing
  // bars in the cell faces (1 mm, open at the corners) towards 400 MPa thickens them until they
  // close every face and the tiling encloses the cell centre (as closed_cage.json at 1.5 mm).
  std::string cage = slurp(pattern_path("closed_cage.json"));
  const auto at = cage.find("\"default_thickness_mm\": 1.5");
  ASSERT_NE(at, std::string::npos);
  cage.replace(at, 27, "\"default_thickness_mm\": 1.0");
  write_file(d + "/cage.json", cage);
  const RunResult c = run("texture fit -q " + d + "/cage.json --E 400MPa --nu 0.3 --resolution 12 --max-iterations 3 -o " +
                          d + "/c");
  EXPECT_EQ(c.code, 3) << c.err;
  const auto cage_stats = stats_of(d + "/c");
  int rejected = 0;
  for (const auto& [why, count] : cage_stats["rejected_by_reason"].items()) {
    EXPECT_EQ(why.find_first_of("0123456789"), std::string::npos) << why;
    rejected += count.get<int>();
  }
  EXPECT_EQ(rejected, cage_stats["rejected_steps"].get<int>());
  EXPECT_GT(cage_stats["rejected_by_reason"].value("the tiling encloses empty space (# voids)", 0), 0)
      << cage_stats.dump();
  // Malformed targets: exit 2, one line, no output.
  write_file(d + "/bad.json", "{\"C\": [[1, 2], [3]]}");
  for (const std::string& target : {std::string("--E 3MPa"), std::string("--E 3MPa --nu 0.7"),
                                    std::string("--E -3MPa --nu 0.1"), "--C " + d + "/bad.json",
                                    "--C " + d + "/missing.json", std::string("--E 3MPa --nu 0.1 --C x.json")}) {
    const RunResult bad = run("texture fit -q " + pattern_path("cross.json") + " " + target + " -o " + d + "/b");
    EXPECT_EQ(bad.code, 2) << target << ": " << bad.err;
    EXPECT_EQ(count_lines(bad.err), 1) << bad.err;
    EXPECT_FALSE(fs::exists(d + "/b")) << target;
  }
}

}  // namespace
}  // namespace fabkit
