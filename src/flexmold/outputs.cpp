#include "flexmold/outputs.h"

#include "core/io/mesh_io.h"
#include "core/io/text_output.h"
#include "core/palette.h"

namespace fabkit::flexmold {

GlbScene preview_scene(const FlexmoldResult& result) {
  const Mesh& sim = result.sim;
  const CutOptimizerResult& cuts = result.cuts;
  GlbScene scene;
  GlbScene::Part pieces{sim, {}, {}, {0.8f, 0.8f, 0.8f}, "pieces"};
  for (int f = 0; f < sim.num_faces(); ++f)
    pieces.face_colors.push_back(hue_color(static_cast<float>(cuts.pieces.face_patch[f] % 12) / 12.0f));
  scene.parts.push_back(std::move(pieces));
  const BBox box = bounding_box(result.object);
  Mesh shifted = sim;
  for (Vec3& p : shifted.positions) p.x() += 1.2 * (box.max - box.min).x();
  GlbScene::Part stretch{shifted, {}, {}, {0.8f, 0.8f, 0.8f}, "max stretch"};
  for (int f = 0; f < sim.num_faces(); ++f)
    stretch.face_colors.push_back(heat_color((cuts.face_max_stretch[f] - 1.0) / (result.max_stretch_limit - 1.0)));
  scene.parts.push_back(std::move(stretch));
  GlbScene::Lines lines;
  lines.polylines = result.cut_lines;
  lines.name = "cuts";
  scene.lines.push_back(std::move(lines));
  return scene;
}

void write_flexmold_outputs(const FlexmoldResult& result, const OutputDir& dir) {
  const Mesh casting = result.mold.solid_in_casting_orientation();
  write_mesh(casting, dir.file("mold.stl"));
  write_3mf(casting, dir.file("mold.3mf"));
  std::vector<std::vector<Vec3>> lines = result.cut_lines;
  for (auto& line : lines)
    for (Vec3& p : line) p = result.mold.casting_rotation * p;
  write_obj_polylines(dir.file("cuts.obj"), lines, "fabkit flexmold cut polylines (mm, casting orientation)");
  write_glb(preview_scene(result), dir.file("preview.glb"));
}

}  // namespace fabkit::flexmold
