// `fabkit texture ...` subcommands (elastic textures, thesis chapter 5).
//   enumerate -o OUT [--wires]   pattern topologies of §5.3 with the count after every filter
//   homogenize CELL -o OUT       C^H of a periodic tet cell made by any tool (.msh, .mesh), or of a
//                                pattern (.json) or .wire inflated and meshed here, §5.4
//   tile PATTERN -o OUT          a printable block of nx × ny × nz cells (STL, 3MF, preview) + cell.msh
#include <array>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <filesystem>

#include "commands.h"
#include "core/error.h"
#include "core/io/mesh_io.h"
#include "core/output.h"
#include "core/report.h"
#include "core/units.h"
#include "texture/cell_mesh.h"
#include "texture/elasticity.h"
#include "texture/enumerate.h"
#include "texture/pattern.h"
#include "texture/tet_homogenize.h"
#include "texture/wire_io.h"

namespace fabkit::cli {

namespace {

struct EnumerateArgs {
  std::string out;
  bool wires = false;
};

std::string wire_name(int id) {
  char name[32];
  std::snprintf(name, sizeof name, "wires/%04d.wire", id);
  return name;
}

int run_enumerate(const EnumerateArgs& args, const GlobalOptions& global) {
  using namespace texture;
  Report report("texture enumerate", global.argc, global.argv);
  Progress progress(global.quiet);
  OutputDir dir(args.out);
  EnumerateOptions options;
  report.parameters()["max_edges"] = options.max_edges;
  report.parameters()["max_valence"] = options.max_valence;
  report.parameters()["intersection_tolerance"] = options.intersection_tolerance;
  report.parameters()["wires"] = args.wires;
  Enumeration e;
  {
    auto stage = report.stage("enumerate", &progress);
    options.progress = [&progress](double f) { progress.update(f); };
    e = enumerate_topologies(options);
  }
  Json stats;
  stats["candidates"] = e.candidates;
  Json stages = Json::array();
  for (const StageCount& s : e.stages) stages.push_back({{"filter", s.filter}, {"count", s.count}});
  stats["stages"] = stages;
  stats["topologies"] = e.topologies.size();
  int printable = 0;
  for (const EnumeratedTopology& t : e.topologies) printable += t.printable_at_default;
  stats["printable_at_default"] = printable;
  Json families = Json::array();
  for (const InterfaceFamily& f : e.families)
    families.push_back({{"id", f.id}, {"key", f.interface.key()}, {"size", f.members.size()}});
  stats["families"] = families;
  stats["enumeration_seconds"] = e.seconds;
  report.results()["stats"] = stats;
  {
    auto stage = report.stage("write", &progress);
    {
      std::FILE* f = std::fopen(dir.file("topologies.json").c_str(), "wb");
      const std::string text = topologies_json(e);
      if (!f || std::fwrite(text.data(), 1, text.size(), f) != text.size() || std::fclose(f) != 0)
        throw InputError(dir.file("topologies.json") + ": cannot write");
    }
    if (args.wires)
      for (size_t i = 0; i < e.topologies.size(); ++i) {
        const EnumeratedTopology& t = e.topologies[i];
        write_wire(dir.file(wire_name(t.id)), expand_pattern(Pattern::from_topology(t.edges)));
        progress.update(static_cast<double>(i + 1) / static_cast<double>(e.topologies.size()));
      }
  }
  report.write(dir.file("report.json"));
  dir.commit();
  std::string counts;
  for (const StageCount& s : e.stages) counts += " -> " + std::to_string(s.count);
  progress.message(std::to_string(e.candidates) + " candidates" + counts + " topologies (" +
                   std::to_string(printable) + " printable at default positions, " +
                   std::to_string(e.families.size()) + " interface families); wrote " + args.out +
                   "/{topologies.json, report.json" + (args.wires ? ", wires/" : "") + "}");
  return 0;
}

void add_enumerate_command(CLI::App& texture, const GlobalOptions& global, Action& action) {
  auto args = std::make_shared<EnumerateArgs>();
  CLI::App* cmd = texture.add_subcommand(
      "enumerate", "Enumerate the pattern topologies of thesis §5.3 (stage counts, families, printability)");
  cmd->add_option("-o,--output", args->out, "Output folder: topologies.json, report.json [, wires/NNNN.wire]")
      ->required();
  cmd->add_flag("--wires", args->wires,
                "Also write every topology as wires/NNNN.wire (full cell, default nodes)");
  cmd->callback(
      [args, &global, &action] { action = [args, &global] { return run_enumerate(*args, global); }; });
}

// Pattern (.json) and .wire inputs: read, checked for printability, inflated and meshed here.
struct CellSourceArgs {
  std::string cell_size;  // empty: the pattern's cell_size_mm (5 mm for a .wire)
  std::string thickness;  // .wire only; empty: 0.5 mm
  std::string d_min;      // empty: 0.3 mm
  int resolution = 0;     // 0: automatic
  bool any_given() const {
    return !cell_size.empty() || !thickness.empty() || !d_min.empty() || resolution != 0;
  }
};

std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

bool is_cell_source(const std::string& path) {
  const std::string ext = lower_extension(path);
  return ext == ".json" || ext == ".wire";
}

std::string mm(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.4g mm", v);
  return text;
}

void add_cell_source_options(CLI::App& cmd, CellSourceArgs& args) {
  cmd.add_option("--cell-size", args.cell_size,
                 "Cell size (e.g. 5mm); geometry and thicknesses scale with it (default: the pattern's "
                 "cell_size_mm, 5mm for .wire)");
  cmd.add_option("--thickness", args.thickness, ".wire only: thickness of every bar (default 0.5mm)");
  cmd.add_option("--d-min", args.d_min, "Thinnest printable bar; thinner ones are rejected (default 0.3mm)");
  cmd.add_option("--resolution", args.resolution,
                 "Mesher grid intervals across the cell (even; 0 = automatic)")
      ->capture_default_str();
}

Json cell_json(const texture::CellMesh& cell) {
  return {{"tets", cell.tets.tets.size()},
          {"volume_fraction", cell.volume_fraction},
          {"min_dihedral_deg", cell.min_dihedral_deg},
          {"max_dihedral_deg", cell.max_dihedral_deg},
          {"snapped_vertices", cell.snapped_vertices},
          {"unsnapped_vertices", cell.unsnapped_vertices},
          {"resolution", cell.resolution},
          {"volume_estimate_fraction", cell.volume_estimate_fraction},
          {"offset_mm", cell.offset_mm},
          {"nodes", cell.tets.nodes.size()}};
}

struct MeshedCell {
  texture::CellMesh cell;
  double seconds = 0.0;  // mesher wall time
};

// Reads a pattern or .wire (stage "read"), checks every thickness at the chosen cell size against
// d_min, meshes the cell (stage "mesh") and rejects disconnected material and enclosed voids.
MeshedCell mesh_cell_source(const std::string& path, const CellSourceArgs& args, Report& report,
                            Progress& progress) {
  using namespace texture;
  const bool wire_file = lower_extension(path) == ".wire";
  if (args.resolution < 0 || args.resolution % 2 != 0 || args.resolution > 400)
    throw InputError("--resolution: must be 0 (automatic) or an even number from 2 to 400, got " +
                     std::to_string(args.resolution));
  if (!wire_file && !args.thickness.empty())
    throw InputError("--thickness: only for .wire inputs (a pattern file has its own thicknesses)");
  const double d_min = args.d_min.empty() ? 0.3 : parse_length_mm(args.d_min, "--d-min");
  double cell_size = args.cell_size.empty() ? 0.0 : parse_length_mm(args.cell_size, "--cell-size");
  const double thickness = args.thickness.empty() ? 0.5 : parse_length_mm(args.thickness, "--thickness");
  report.set_input(path);
  WireNetwork wire;
  {
    auto stage = report.stage("read", &progress);
    if (wire_file) {
      wire = read_wire(path);
      if (cell_size == 0.0) cell_size = 5.0;
      wire.cell_size_mm = cell_size;
      wire.thickness_on = ThicknessOn::kNodes;
      wire.thickness_mm.assign(wire.positions.size(), thickness);
      if (thickness < d_min)
        throw InputError(path + ": every node orbit: thickness " + mm(thickness) +
                         " (--thickness) is below d_min " + mm(d_min) + " (--d-min)");
      report.parameters()["thickness_mm"] = thickness;
    } else {
      const Pattern pattern = read_pattern(path);
      if (cell_size == 0.0) cell_size = pattern.cell_size_mm;
      const double scale = cell_size / pattern.cell_size_mm;
      const std::vector<int> orbits = pattern.node_orbits();
      for (size_t k = 0; k < pattern.thickness_mm.size(); ++k) {
        const double t = pattern.thickness_mm[k] * scale;
        if (t < d_min * (1.0 - 1e-12)) {
          const std::string orbit = pattern.thickness_on == ThicknessOn::kNodes
                                        ? "node orbit " + base_nodes()[orbits[k]].name
                                        : "edge orbit " + base_edge_name(pattern.edges[k]);
          throw InputError(path + ": " + orbit + ": thickness " + mm(t) + " at the " + mm(cell_size) +
                           " cell (" + mm(pattern.thickness_mm[k]) + " at the pattern's " +
                           mm(pattern.cell_size_mm) + ") is below d_min " + mm(d_min) + " (--d-min)");
        }
      }
      wire = expand_pattern(pattern);
    }
  }
  report.parameters()["cell_size_mm"] = cell_size;
  report.parameters()["d_min_mm"] = d_min;
  report.parameters()["resolution"] = args.resolution;
  CellMeshOptions options;
  options.resolution = args.resolution;
  options.cell_size_mm = cell_size;
  MeshedCell out;
  TilingConnectivity connectivity;
  {
    auto stage = report.stage("mesh", &progress);
    options.progress = [&progress](double f) { progress.update(f); };
    const auto t0 = std::chrono::steady_clock::now();
    try {
      out.cell = mesh_cell(wire, options);
    } catch (const InputError& e) {
      throw InputError(path + ": " + e.what());
    }
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    connectivity = material_connectivity(out.cell);
  }
  if (!connectivity.connected()) throw InputError(path + ": geometry is disconnected: " + connectivity.describe());
  if (out.cell.enclosed_voids > 0)
    throw InputError(path + ": encloses " + std::to_string(out.cell.enclosed_voids) +
                     " void(s) that resin/powder cannot leave");
  return out;
}

struct TileArgs {
  std::string input;
  std::string out;
  std::string cells = "3x3x1";
  CellSourceArgs cell;
};

// "AxBxC" with whole numbers 1..50.
std::array<int, 3> parse_cells(const std::string& text) {
  const InputError bad("--cells: expected AxBxC with whole numbers from 1 to 50 (e.g. 3x3x1), got \"" + text +
                       "\"");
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
  using namespace texture;
  Report report("texture tile", global.argc, global.argv);
  Progress progress(global.quiet);
  if (!is_cell_source(args.input))
    throw InputError(args.input + ": texture tile needs a pattern (.json) or a wire network (.wire)");
  const std::array<int, 3> n = parse_cells(args.cells);
  OutputDir dir(args.out);
  report.parameters()["cells"] = n;
  const MeshedCell meshed = mesh_cell_source(args.input, args.cell, report, progress);
  const CellMesh& cell = meshed.cell;
  Mesh block;
  SurfaceCheck check;
  {
    auto stage = report.stage("tile", &progress);
    block = tile_surface(cell, n[0], n[1], n[2]);
    check = check_surface(block);
  }
  if (!check.closed || !check.manifold)
    throw InternalError("tiled surface of " + args.input + " is not a closed manifold (" +
                        std::to_string(check.boundary_edges) + " boundary edges, " +
                        std::to_string(check.non_manifold_edges) + " non-manifold edges, " +
                        std::to_string(check.non_manifold_vertices) + " non-manifold vertices)");
  const double s = cell.cell_size_mm;
  Json stats;
  stats["cells"] = n;
  stats["cell_size_mm"] = s;
  stats["block_size_mm"] = {n[0] * s, n[1] * s, n[2] * s};
  stats["resolution"] = cell.resolution;
  stats["cell"] = cell_json(cell);
  stats["surface"] = {{"vertices", block.num_vertices()},
                      {"faces", block.num_faces()},
                      {"closed", check.closed},
                      {"manifold", check.manifold},
                      {"volume_mm3", check.volume}};
  report.results()["stats"] = stats;
  {
    auto stage = report.stage("write", &progress);
    write_mesh(block, dir.file("tile.stl"));
    progress.update(0.4);
    write_3mf(block, dir.file("tile.3mf"));
    progress.update(0.7);
    GlbScene scene;
    scene.parts.push_back({block, {}, {}, {0.85f, 0.55f, 0.25f}, "tile"});
    write_glb(scene, dir.file("preview.glb"));
    progress.update(0.8);
    write_msh(cell.tets, dir.file("cell.msh"));
  }
  report.write(dir.file("report.json"));
  dir.commit();
  char line[200];
  std::snprintf(line, sizeof line, "%dx%dx%d cells of %.4g mm (%.4g x %.4g x %.4g mm), volume fraction %.4f",
                n[0], n[1], n[2], s, n[0] * s, n[1] * s, n[2] * s, cell.volume_fraction);
  progress.message(std::string(line) + ", " + std::to_string(block.num_faces()) +
                   " faces, closed manifold; wrote " + args.out +
                   "/{tile.stl, tile.3mf, preview.glb, cell.msh, report.json}");
  return 0;
}

void add_tile_command(CLI::App& texture, const GlobalOptions& global, Action& action) {
  auto args = std::make_shared<TileArgs>();
  CLI::App* cmd = texture.add_subcommand(
      "tile", "Inflate and mesh a pattern (.json) or .wire, and tile it into a printable block (STL, 3MF)");
  cmd->add_option("pattern", args->input, "Pattern file (.json) or wire network (.wire, with --thickness)")
      ->required();
  cmd->add_option(
         "-o,--output", args->out,
         "Output folder: tile.stl, tile.3mf, preview.glb, cell.msh (the periodic cell's tets), report.json")
      ->required();
  cmd->add_option("--cells", args->cells, "Block size in cells, AxBxC (each 1..50)")->capture_default_str();
  add_cell_source_options(*cmd, args->cell);
  cmd->callback([args, &global, &action] { action = [args, &global] { return run_tile(*args, global); }; });
}

struct HomogenizeArgs {
  std::string input;
  std::string out;
  std::string youngs = "200MPa";  // thesis §5.2 "Base Material"
  double poisson = 0.35;
  CellSourceArgs cell;
};

Json matrix_json(const texture::Matrix6d& m) {
  Json rows = Json::array();
  for (int i = 0; i < 6; ++i) {
    Json row = Json::array();
    for (int j = 0; j < 6; ++j) row.push_back(m(i, j));
    rows.push_back(row);
  }
  return rows;
}

int run_homogenize(const HomogenizeArgs& args, const GlobalOptions& global) {
  using namespace texture;
  Report report("texture homogenize", global.argc, global.argv);
  Progress progress(global.quiet);
  const bool source = is_cell_source(args.input);
  if (!source && args.cell.any_given())
    throw InputError(
        args.input +
        ": --cell-size, --thickness, --d-min and --resolution are only for pattern (.json) and .wire "
        "inputs");
  OutputDir dir(args.out);
  TetHomogenizationOptions options;
  options.youngs_modulus_mpa = parse_modulus_mpa(args.youngs, "--E");
  options.poisson_ratio = args.poisson;
  if (!(args.poisson > -1.0 && args.poisson < 0.5)) throw InputError("--nu: must lie in (-1, 0.5)");
  report.parameters()["E_mpa"] = options.youngs_modulus_mpa;
  report.parameters()["nu"] = options.poisson_ratio;
  TetMesh mesh;
  MeshedCell meshed;
  if (source) {
    meshed = mesh_cell_source(args.input, args.cell, report, progress);
    options.cell_min = Vec3::Zero();
    options.cell_max = Vec3::Constant(meshed.cell.cell_size_mm);
    report.parameters()["solver"] = "cubic (O_h-symmetric octant)";
  } else {
    report.set_input(args.input);
    auto stage = report.stage("read", &progress);
    mesh = read_tet_mesh(args.input);
  }
  TetHomogenizationResult r;
  Matrix6d s;
  {
    auto stage = report.stage("homogenize", &progress);
    try {
      // The mesher's cells are exactly O_h-symmetric: C^H is cubic and the octant suffices.
      r = source ? homogenize_cubic_cell(meshed.cell.tets, options) : homogenize_tets(mesh, options);
      s = compliance(r.stiffness);
    } catch (const InputError& e) {
      throw InputError(args.input + ": " + e.what());
    }
  }
  const EngineeringConstants ec = engineering_constants(s);
  Json stats;
  stats["convention"] = "Voigt order xx, yy, zz, yz, zx, xy with engineering shear strains; C44 = C_yzyz; MPa";
  stats["C"] = matrix_json(r.stiffness);
  stats["S"] = matrix_json(s);
  stats["E"] = {ec.youngs_modulus.x(), ec.youngs_modulus.y(), ec.youngs_modulus.z()};
  // nu per axis pair: nu_xy, nu_yz, nu_zx with nu_ij = -S_ij / S_ii.
  stats["nu"] = {ec.poisson_ratio(0, 1), ec.poisson_ratio(1, 2), ec.poisson_ratio(2, 0)};
  stats["G"] = {ec.shear_modulus.x(), ec.shear_modulus.y(), ec.shear_modulus.z()};  // G_yz, G_zx, G_xy
  stats["anisotropy"] = cubic_anisotropy(r.stiffness);  // A = 2(1+nu)G/E, eq. 5.2
  stats["volume_fraction"] = r.volume_fraction;
  stats["tets"] = r.tets;
  stats["dofs"] = r.dofs;
  stats["seconds"] = {{"setup", r.seconds_setup}, {"factor", r.seconds_factor}, {"solve", r.seconds_solve}};
  if (source) {
    stats["seconds"]["mesh"] = meshed.seconds;
    stats["cell"] = cell_json(meshed.cell);
  }
  report.results()["stats"] = stats;
  report.write(dir.file("report.json"));
  dir.commit();
  progress.message("volume fraction " + std::to_string(r.volume_fraction) + ", E_x " +
                   std::to_string(ec.youngs_modulus.x()) + " MPa, nu_xy " + std::to_string(ec.poisson_ratio(0, 1)) +
                   ", G_yz " + std::to_string(ec.shear_modulus.x()) + " MPa (" + std::to_string(r.tets) +
                   " tets, " + std::to_string(r.dofs) + " dofs); wrote " + args.out + "/report.json");
  return 0;
}

void add_homogenize_command(CLI::App& texture, const GlobalOptions& global, Action& action) {
  auto args = std::make_shared<HomogenizeArgs>();
  CLI::App* cmd = texture.add_subcommand(
      "homogenize",
      "Homogenized elasticity of a periodic tet cell (.msh Gmsh 2.2, .mesh Medit) or of a pattern (.json) or "
      ".wire meshed here, quadratic tets");
  cmd->add_option(
         "cell", args->input,
         "Periodic linear tet mesh of the cell's material (its bbox is the cell), or a pattern (.json) "
         "or .wire to inflate and mesh")
      ->required();
  cmd->add_option("-o,--output", args->out, "Output folder: report.json")->required();
  cmd->add_option("--E", args->youngs, "Young's modulus of the base material (e.g. 200MPa)")->capture_default_str();
  cmd->add_option("--nu", args->poisson, "Poisson's ratio of the base material")->capture_default_str();
  add_cell_source_options(*cmd, args->cell);
  cmd->callback(
      [args, &global, &action] { action = [args, &global] { return run_homogenize(*args, global); }; });
}

}  // namespace

void add_texture_command(CLI::App& app, const GlobalOptions& global, Action& action) {
  CLI::App* texture =
      app.add_subcommand("texture", "Elastic textures: printable periodic microstructures (chapter 5)");
  texture->require_subcommand(1);
  add_enumerate_command(*texture, global, action);
  add_homogenize_command(*texture, global, action);
  add_tile_command(*texture, global, action);
}

}  // namespace fabkit::cli
