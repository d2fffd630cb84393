// End-to-end tests of the fabkit binary: exit codes, one-line messages, nothing left behind.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "testing.h"

namespace fabkit {
namespace {

namespace fs = std::filesystem;

struct RunResult {
  int code = -1;
  std::string out;
  std::string err;
};

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

RunResult run(const std::string& args) {
  const std::string dir = testing::temp_dir();
  const std::string cmd = std::string(FABKIT_BINARY) + " " + args + " >" + dir + "/out 2>" + dir + "/err </dev/null";
  const int status = std::system(cmd.c_str());
  RunResult r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.out = slurp(dir + "/out");
  r.err = slurp(dir + "/err");
  return r;
}

void write_file(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

int count_lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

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
  const int expected[] = {155245, 17049, 16743, 9931, 1205};  // issue 3: the authors' enumerator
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
