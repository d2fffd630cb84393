// Shared test helpers: where the test models live, and loading them.
#pragma once

#include <string>

#include "core/mesh.h"

namespace fabkit::testing {

//! Path of a libcgal-demo model extracted by scripts/setup.sh, e.g. model_path("bunny00").
std::string model_path(const std::string& name);
//! Reads a libcgal-demo model (fails the test with a clear message if setup was not run).
Mesh load_model(const std::string& name);
//! The same, uniformly scaled about the origin so that its largest bounding-box extent is size_mm.
Mesh load_model_scaled(const std::string& name, double size_mm);
//! A fresh empty temporary directory, removed at process exit.
std::string temp_dir();
//! Where this build keeps things (absolute paths), compiled into testing.cpp alone so that every
//! other test file compiles to the same object in any checkout (ccache reuses it in a fresh clone).
const char* binary_path();          //!< the fabkit CLI
const char* data_dir();             //!< libcgal-demo's meshes, extracted by scripts/setup.sh
const char* test_data_dir();        //!< tests/data
const char* test_tools_dir();       //!< tests/tools
const char* source_dir();           //!< the checkout

//! Whether the suite runs under CI (environment variable CI set, and not "0" or "false"): there a
//! missing external checker (PrusaSlicer, ezdxf, rsvg-convert, python3) fails the test instead of
//! skipping it, so that a green run means every check ran (scripts/setup.sh installs them all).
bool in_ci();
//! Whether `command -v NAME` finds a program.
bool have_program(const std::string& name);

//! What an 8-bit PNG shows, read by tests/tools/png_colours.py (Python's zlib, not fabkit):
//! per colour class the pixel count and bounding box (pixels; −1 when empty). `ok` false (and
//! `error` set) when the script failed.
struct PngColours {
  struct Box {
    int count = 0, x0 = -1, y0 = -1, x1 = -1, y1 = -1;
  };
  bool ok = false;
  std::string error;
  int width = 0, height = 0;
  Box red;               //!< fully covered red pixels (r > 150, g and b < 50)
  Box reddish, bluish;   //!< red or blue ink, antialiased hairlines included
  Box ink;               //!< every pixel that is not near-white
};
PngColours png_colours(const std::string& png);

}  // namespace fabkit::testing

#define FABKIT_BINARY ::fabkit::testing::binary_path()
#define FABKIT_DATA_DIR ::fabkit::testing::data_dir()
#define FABKIT_TEST_DATA_DIR ::fabkit::testing::test_data_dir()
#define FABKIT_TEST_TOOLS_DIR ::fabkit::testing::test_tools_dir()
#define FABKIT_SOURCE_DIR ::fabkit::testing::source_dir()

//! In a test body: skips the test (fails it under CI) unless `available`; `what` names the tool
//! and its Debian package.
#define FABKIT_REQUIRE_TOOL(available, what)                                                   \
  do {                                                                                         \
    if (!(available)) {                                                                        \
      if (::fabkit::testing::in_ci()) FAIL() << what << " is missing (CI requires it; scripts/setup.sh installs it)"; \
      GTEST_SKIP() << what << " is missing: not checked";                                      \
    }                                                                                          \
  } while (false)
