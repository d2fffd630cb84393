// `fabkit texture tile PATTERN -o OUT`: a printable block of nx × ny × nz cells
// (texture/tile_pipeline.h): tile.stl, tile.3mf, preview.glb, cell.msh and report.json.
#include <cctype>

#include "commands.h"
#include "core/error.h"
#include "core/output.h"
#include "texture/tile_pipeline.h"
#include "texture_args.h"

namespace fabkit::cli {

namespace {

struct TileArgs {
  std::string input, out;
  std::string cells = "3x3x1";
  CellSourceArgs cell;
};

// "AxBxC" with whole numbers 1..50.
std::array<int, 3> parse_cells(const std::string& text) {
  const InputError bad("--cells: expected AxBxC with whole numbers from 1 to 50 (e.g. 3x3x1), got \"" + text + "\"");
  std::array<int, 3> n{};
  size_t pos = 0;
  for (int k = 0; k < 3; ++k) {
    if (k > 0) {
      if (pos >= text.size() || (text[pos] != 'x' && text[pos] != 'X')) throw bad;
      ++pos;
    }
    const size_t begin = pos;
    long value = 0;
    while (pos < text.size() && std::isdigit(static_cast<unsigned char>(text[pos])) && pos - begin < 4)
      value = 10 * value + (text[pos++] - '0');
    if (pos == begin || value < 1 || value > 50) throw bad;
    n[k] = static_cast<int>(value);
  }
  if (pos != text.size()) throw bad;
  return n;
}

int run_tile(const TileArgs& args, const GlobalOptions& global) {
  Report report("texture tile", global.argc, global.argv);
  Progress progress(global.quiet);
  if (!texture::is_cell_source(args.input))
    throw InputError(args.input + ": texture tile needs a pattern (.json) or a wire network (.wire)");
  texture::TileOptions o;
  o.cells = parse_cells(args.cells);
  OutputDir dir(args.out);
  report.parameters()["cells"] = o.cells;
  o.source = args.cell.options();
  report.set_input(args.input);
  texture::CellSource source;
  {
    auto stage = report.stage("read", &progress);
    source = texture::read_cell_source(args.input, o.source);
  }
  record_cell_source(report.parameters(), source, o.source);
  const texture::TileResult r = texture::tile(source, o, progress.callback());
  report.add_stages(r.stages);
  report.results()["stats"] = r.stats.to_json();
  {
    auto stage = report.stage("write", &progress);
    write_tile_outputs(r, dir, progress.callback());
  }
  report.write(dir.file("report.json"));
  dir.commit();
  progress.message(r.summary() + "; wrote " + args.out + "/{" + texture::kTileOutputs + ", report.json}");
  return 0;
}

}  // namespace

void add_texture_tile_command(CLI::App& texture, const GlobalOptions& global, Action& action) {
  auto args = std::make_shared<TileArgs>();
  CLI::App* cmd = texture.add_subcommand(
      "tile", "Inflate and mesh a pattern (.json) or .wire, and tile it into a printable block (STL, 3MF)");
  cmd->add_option("pattern", args->input, "Pattern file (.json) or wire network (.wire, with --thickness)")
      ->required();
  cmd->add_option("-o,--output", args->out,
                  "Output folder: tile.stl, tile.3mf, preview.glb, cell.msh (the periodic cell's tets), report.json")
      ->required();
  cmd->add_option("--cells", args->cells, "Block size in cells, AxBxC (each 1..50)")->capture_default_str();
  add_cell_source_options(*cmd, args->cell);
  cmd->callback([args, &global, &action] { action = [args, &global] { return run_tile(*args, global); }; });
}

}  // namespace fabkit::cli
