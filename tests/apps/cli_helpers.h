// Running the fabkit CLI from a test: exit code and captured output of a run, files read and
// written whole, report.json's results.stats, and the check every refused run must pass.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "testing.h"

namespace fabkit {
namespace fs = std::filesystem;

struct RunResult {
  int code = -1;
  std::string out;
  std::string err;
};

inline std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline RunResult run(const std::string& args) {
  const std::string dir = testing::temp_dir();
  const std::string cmd = std::string(FABKIT_BINARY) + " " + args + " >" + dir + "/out 2>" + dir + "/err </dev/null";
  const int status = std::system(cmd.c_str());
  RunResult r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.out = slurp(dir + "/out");
  r.err = slurp(dir + "/err");
  return r;
}

inline void write_file(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

inline int count_lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

// A refused run of `fabkit ARGS -q -o OUT`: exit CODE, one line on stderr containing EXPECT,
// nothing on stdout, and nothing written (not even a temporary folder beside OUT).
inline void expect_refused(const std::string& args, int code, const std::string& expect) {
  const std::string outdir = testing::temp_dir();
  const RunResult r = run(args + " -q -o " + outdir + "/out");
  EXPECT_EQ(r.code, code) << args << ": " << r.err;
  EXPECT_EQ(count_lines(r.err), 1) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_NE(r.err.find(expect), std::string::npos) << args << ": " << r.err;
  EXPECT_TRUE(fs::is_empty(outdir)) << "partial output left behind for " << args;
}

// report.json's results.stats in `folder`.
inline nlohmann::json stats_of(const std::string& folder) {
  return nlohmann::json::parse(slurp(folder + "/report.json"))["results"]["stats"];
}

}  // namespace fabkit
