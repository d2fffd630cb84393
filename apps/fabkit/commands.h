// Subcommands of the fabkit CLI. Each add_*_command registers its options on `app` and sets
// `action` to the function main() runs after parsing; the CLI only parses options, calls the
// library, and lets exceptions reach main() where they become exit codes.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>

#include "core/mesh.h"
#include "core/report.h"

namespace fabkit::cli {

struct GlobalOptions {
  bool quiet = false;
  int argc = 0;
  const char* const* argv = nullptr;
};

using Action = std::function<int()>;

void add_info_command(CLI::App& app, const GlobalOptions& global, Action& action);
void add_repair_command(CLI::App& app, const GlobalOptions& global, Action& action);
void add_demo_command(CLI::App& app, const GlobalOptions& global, Action& action);
void add_field_command(CLI::App& app, const GlobalOptions& global, Action& action);
void add_texture_command(CLI::App& app, const GlobalOptions& global, Action& action);
void add_texture_tile_command(CLI::App& texture, const GlobalOptions& global, Action& action);
void add_texture_fit_command(CLI::App& texture, const GlobalOptions& global, Action& action);
void add_texture_library_commands(CLI::App& texture, const GlobalOptions& global, Action& action);
void add_texture_homogenize_command(CLI::App& texture, const GlobalOptions& global, Action& action);
void add_joinery_command(CLI::App& app, const GlobalOptions& global, Action& action);
void add_flexmold_command(CLI::App& app, const GlobalOptions& global, Action& action);

//! Checks an option value like "400mm" and returns millimetres (InputError otherwise).
double length_option(const std::string& text, const std::string& name);

//! What every mesh command does first: records the input (path, SHA-256) in the report, reads it
//! (stage "read") and, if `size` is not empty, rescales it so its largest extent is that length.
Mesh read_input(const std::string& path, const std::string& size, Report& report, Progress& progress);

}  // namespace fabkit::cli
