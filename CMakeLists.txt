cmake_minimum_required(VERSION 3.22)
project(fabkit VERSION 0.1.0 LANGUAGES CXX)

option(FABKIT_BUILD_TESTS "Build the GoogleTest suites" ON)
option(FABKIT_BUILD_BENCH "Build the Google Benchmark micro-benchmarks" OFF)
option(FABKIT_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
# The Python module (python/) loads into an uninstrumented interpreter, so the sanitizer build
# leaves it out; its tests run in the Release pass.
if(FABKIT_SANITIZE)
  set(fabkit_python_default OFF)
else()
  set(fabkit_python_default ON)
endif()
option(FABKIT_BUILD_PYTHON "Build the Python module `fabkit` (pybind11) into build/python" ${fabkit_python_default})

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
# The static libraries also go into the Python module, a shared object.
if(FABKIT_BUILD_PYTHON)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
endif()
list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

# --- dependencies: Debian 12 packages only (scripts/setup.sh installs them) ---
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(CGAL REQUIRED)
find_package(CHOLMOD REQUIRED)
find_package(Ceres REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(POLYCLIPPING REQUIRED IMPORTED_TARGET polyclipping)
pkg_check_modules(LIB3MF REQUIRED IMPORTED_TARGET lib3MF)

# Git commit baked into reports.
execute_process(COMMAND git rev-parse --short=12 HEAD WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
                OUTPUT_VARIABLE FABKIT_GIT_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT FABKIT_GIT_COMMIT)
  set(FABKIT_GIT_COMMIT "unknown")
endif()
# Re-run the configuration when HEAD moves (a commit, a checkout), so an incremental build does
# not report the commit it was first configured at.
execute_process(COMMAND git rev-parse --absolute-git-dir WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
                OUTPUT_VARIABLE FABKIT_GIT_DIR OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(FABKIT_GIT_DIR AND EXISTS "${FABKIT_GIT_DIR}/HEAD")
  set(FABKIT_GIT_DEPENDS "${FABKIT_GIT_DIR}/HEAD")
  execute_process(COMMAND git symbolic-ref -q HEAD WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
                  OUTPUT_VARIABLE FABKIT_GIT_REF OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  foreach(f "${FABKIT_GIT_REF}" packed-refs)
    if(f AND EXISTS "${FABKIT_GIT_DIR}/${f}")
      list(APPEND FABKIT_GIT_DEPENDS "${FABKIT_GIT_DIR}/${f}")
    endif()
  endforeach()
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${FABKIT_GIT_DEPENDS})
endif()

# Per-target warnings and sanitizers (no global CMAKE_CXX_FLAGS; STYLE.md).
add_library(fabkit_options INTERFACE)
# -Wno-restrict: GCC 12 false positive on std::string concatenation (GCC bug 105329).
target_compile_options(fabkit_options INTERFACE -Wall -Wextra -Wno-unused-parameter -Wno-restrict)
if(FABKIT_SANITIZE)
  target_compile_options(fabkit_options INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
                                                  -fno-sanitize-recover=undefined
                                                  # the same objects from every clone: ccache
                                                  # (scripts/build.sh) then serves a fresh clone
                                                  "-fdebug-prefix-map=${CMAKE_SOURCE_DIR}=.")
  target_link_options(fabkit_options INTERFACE -fsanitize=address,undefined)
endif()

add_subdirectory(src/core)
add_subdirectory(src/texture)
add_subdirectory(src/joinery)
if(EXISTS ${PROJECT_SOURCE_DIR}/src/flexmold/CMakeLists.txt)
  add_subdirectory(src/flexmold)  # FlexMolds (chapter 4), being built up module by module
endif()
add_subdirectory(apps/fabkit)
if(FABKIT_BUILD_PYTHON)
  add_subdirectory(python)
endif()

if(FABKIT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(FABKIT_BUILD_BENCH)
  add_subdirectory(bench)
endif()
