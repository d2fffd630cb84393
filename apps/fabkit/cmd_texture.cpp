// `fabkit texture ...` subcommands (elastic textures, thesis chapter 5). Being written.
#include "commands.h"

namespace fabkit::cli {

void add_texture_command(CLI::App& app, const GlobalOptions& global, Action& action) {
  app.add_subcommand("texture", "Elastic textures: printable periodic microstructures (chapter 5)");
}

}  // namespace fabkit::cli
