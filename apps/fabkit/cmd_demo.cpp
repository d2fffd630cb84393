// `fabkit demo`: the main job on an embedded default, so a new user sees fabkit work before they
// have a model of their own. For now: a procedural genus-2 shape, its `info` report, a preview.
#include <cstdio>
#include <iostream>

#include "commands.h"
#include "core/io/mesh_io.h"
#include "core/output.h"
#include "core/report.h"
#include "core/shapes.h"
#include "core/validate.h"

namespace fabkit::cli {

namespace {

int run_demo(const std::string& out, const GlobalOptions& global) {
  Report report("demo", global.argc, global.argv);
  Progress progress(global.quiet);
  OutputDir dir(out);
  Mesh mesh;
  {
    auto stage = report.stage("shape", &progress);
    mesh = shapes::genus_slab(2, 4);
    scale_to_size(mesh, 100.0);
  }
  report.parameters()["shape"] = "genus_slab(genus=2, n=4)";
  report.parameters()["size_mm"] = 100.0;
  MeshInfo info;
  {
    auto stage = report.stage("info", &progress);
    info = mesh_info(mesh);
  }
  report.results()["info"] = to_json(info);
  {
    auto stage = report.stage("write", &progress);
    write_mesh(mesh, dir.file("demo.off"));
    GlbScene scene;
    GlbScene::Part part;
    part.mesh = mesh;
    part.name = "demo";
    // Colour faces by normal direction so the preview shows the shape clearly.
    for (int f = 0; f < mesh.num_faces(); ++f) {
      const Vec3 n = face_normal(mesh, f);
      part.face_colors.emplace_back(0.5f + 0.5f * float(n.x()), 0.5f + 0.5f * float(n.y()), 0.5f + 0.5f * float(n.z()));
    }
    scene.parts.push_back(std::move(part));
    write_glb(scene, dir.file("preview.glb"));
  }
  report.write(dir.file("report.json"));
  dir.commit();
  std::printf("fabkit demo: a procedural genus-2 slab, 100 mm long\n");
  std::printf("  vertices %d, faces %d, components %d, genus %d, watertight %s, self-intersections %d\n",
              info.vertices, info.faces, info.components, info.genus.value_or(-1), info.watertight ? "yes" : "no",
              info.self_intersections);
  std::printf("  volume %.1f mm^3, bbox %.1f x %.1f x %.1f mm\n", info.volume.value_or(0.0),
              info.bbox.extent().x(), info.bbox.extent().y(), info.bbox.extent().z());
  std::printf("  wrote %s/{demo.off, preview.glb, report.json}\n", out.c_str());
  return 0;
}

}  // namespace

void add_demo_command(CLI::App& app, const GlobalOptions& global, Action& action) {
  auto out = std::make_shared<std::string>("fabkit-demo");
  CLI::App* cmd = app.add_subcommand("demo", "Run fabkit on a bundled procedural shape");
  cmd->add_option("-o,--output", *out, "Output folder")->capture_default_str();
  cmd->callback([out, &global, &action] { action = [out, &global] { return run_demo(*out, global); }; });
}

}  // namespace fabkit::cli
