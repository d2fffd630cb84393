#include "joinery/outputs.h"

#include <algorithm>
#include <cstdio>

#include "core/io/mesh_io.h"
#include "core/io/text_output.h"
#include "core/palette.h"
#include "joinery/assembly_html.h"
#include "joinery/sheet_files.h"

namespace fabkit::joinery {

namespace {

Json vec_json(const Vec3& v) { return {v.x(), v.y(), v.z()}; }

// Piece s of n in structure.glb and assembly.html.
Eigen::Vector3f piece_color(int s, int n) {
  return hue_color(static_cast<float>(s) / static_cast<float>(std::max(1, n)));
}

}  // namespace

Json assembly_json(const JoineryResult& result) {
  Json steps = Json::array();
  for (const AssemblyStep& step : result.steps) {
    const int s = step.piece;
    const Slice& slice = result.structure.slices[s];
    steps.push_back({{"step", step.step},
                     {"piece", result.parts[s].name},
                     {"slice", slice.source + 1},
                     {"sheet", result.packing.placements[s].sheet + 1},
                     {"plane_origin_mm", vec_json(slice.plane.origin)},
                     {"plane_normal", vec_json(slice.plane.normal())},
                     {"insertion", step.how},
                     {"insertion_direction", vec_json(slice.insertion)},
                     {"plugs_onto", step.plugs_onto},
                     {"mates", step.mates}});
  }
  return {{"method", method_name(result.method)}, {"steps", steps}};
}

void write_joinery_outputs(const JoineryResult& result, const OutputDir& dir) {
  const std::string title = "fabkit joinery: " + result.input_name + " (" + method_name(result.method) + ")";
  const auto& parts = result.parts;
  const int n_pieces = static_cast<int>(parts.size());
  for (int k = 0; k < result.packing.sheets; ++k) {
    char name[64];
    std::snprintf(name, sizeof name, "sheets/sheet-%02d", k + 1);
    write_sheet_svg(dir.file(std::string(name) + ".svg"), parts, result.packing, k, result.sheet);
    write_sheet_dxf(dir.file(std::string(name) + ".dxf"), parts, result.packing, k, result.sheet);
  }
  write_text_file(dir.file("assembly.json"), assembly_json(result).dump(2));

  std::vector<AssemblyPieceView> views(n_pieces);
  for (int s = 0; s < n_pieces; ++s) {
    const Eigen::Vector3f c = piece_color(s, n_pieces);
    views[s] = {result.structure.slices[s].plane, result.regions[s], parts[s].name,
                result.packing.placements[s].sheet + 1, {c[0], c[1], c[2]}};
  }
  std::vector<AssemblyStepView> step_views;
  for (const AssemblyStep& step : result.steps) {
    AssemblyStepView view;
    view.piece = step.piece;
    view.direction = result.structure.slices[step.piece].insertion;
    for (const Joint& j : result.structure.joints)
      if (j.a == step.piece) view.onto.push_back(parts[j.b].name);
    view.note = step.how;
    step_views.push_back(std::move(view));
  }
  write_assembly_html(dir.file("assembly.html"), views, step_views, title);

  // structure.glb: the input in grey and every piece's outline at ±τ/2 in its colour.
  const double thickness = result.thickness_mm;
  GlbScene scene;
  scene.parts.push_back({result.mesh, {}, {}, {0.85f, 0.85f, 0.85f}, "input"});
  for (int s = 0; s < n_pieces; ++s) {
    GlbScene::Lines lines;
    lines.color = piece_color(s, n_pieces);
    const Slice& slice = result.structure.slices[s];
    for (double side : {-0.5, 0.5})
      for (const Polygon2& ring : result.regions[s]) {
        std::vector<Vec3> loop;
        for (const Vec2& p : ring) loop.push_back(slice.plane.to_3d(p) + side * thickness * slice.plane.normal());
        if (!loop.empty()) loop.push_back(loop.front());
        lines.polylines.push_back(std::move(loop));
      }
    scene.lines.push_back(std::move(lines));
  }
  write_glb(scene, dir.file("structure.glb"));
}

}  // namespace fabkit::joinery
