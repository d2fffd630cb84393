// fabkit command-line entry point. Exit codes (README): 0 ok, 1 internal error,
// 2 bad input or usage, 3 no feasible result.
#include <iostream>

#include "commands.h"
#include "core/error.h"
#include "core/output.h"
#include "core/report.h"

namespace {

constexpr int kExitOk = 0;
constexpr int kExitInternal = 1;
constexpr int kExitInput = 2;
constexpr int kExitInfeasible = 3;

// Messages are one line: newlines inside them would break scripts that grep stderr.
std::string one_line(std::string s) {
  for (char& c : s)
    if (c == '\n' || c == '\r') c = ' ';
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace fabkit;
  remove_outputs_on_signals();  // Ctrl-C or a kill leaves no half-written output folder
  CLI::App app{"fabkit: turn 3D models into things cheap machines can make", "fabkit"};
  app.require_subcommand(1);
  app.fallthrough();  // global flags (-q) may follow the subcommand
  app.set_version_flag("--version", fabkit_version() + " (" + fabkit_git_commit() + ")");
  cli::GlobalOptions global;
  global.argc = argc;
  global.argv = argv;
  app.add_flag("-q,--quiet", global.quiet, "No progress on stderr");
  cli::Action action;
  cli::add_info_command(app, global, action);
  cli::add_repair_command(app, global, action);
  cli::add_field_command(app, global, action);
  cli::add_texture_command(app, global, action);
  cli::add_joinery_command(app, global, action);
  cli::add_flexmold_command(app, global, action);
  cli::add_demo_command(app, global, action);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "fabkit: " << one_line(e.what()) << " (see fabkit --help)\n";
    return kExitInput;
  }
  try {
    return action ? action() : kExitOk;
  } catch (const InputError& e) {
    std::cerr << "fabkit: error: " << one_line(e.what()) << "\n";
    return kExitInput;
  } catch (const InfeasibleError& e) {
    std::cerr << "fabkit: no feasible result: " << one_line(e.what()) << "\n";
    return kExitInfeasible;
  } catch (const std::bad_alloc&) {
    std::cerr << "fabkit: internal error: out of memory\n";
    return kExitInternal;
  } catch (const std::exception& e) {
    std::cerr << "fabkit: internal error: " << one_line(e.what()) << "\n";
    return kExitInternal;
  }
}
