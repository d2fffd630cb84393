#include "core/field/field_pipeline.h"

#include <algorithm>
#include <map>

#include "core/error.h"

namespace fabkit {

FieldResult compute_field(Mesh mesh, const FieldPipelineOptions& options, const ProgressCallback& progress) {
  StageLog log(progress);
  FieldResult r;
  if (options.size_mm > 0) scale_to_size(mesh, options.size_mm);
  {
    auto stage = log.stage("validate");
    RepairOptions repair_options;
    if (const auto cb = log.detail_callback())
      repair_options.on_progress = [cb](double f, const char* what) { cb(f, what); };
    r.mesh = prepare_input(mesh, options.input_name, options.repair, &r.repair, repair_options);
  }
  for (const std::string& a : r.repair.actions) log.message("repair: " + a);
  const Topology topo = build_topology(r.mesh);
  {
    auto stage = log.stage("cross field");
    if (!options.field_file.empty()) {
      if (r.repair.changed())
        throw InputError(options.field_file +
                         ": the mesh needed repair, so its faces no longer match this field; "
                         "repair it first (fabkit repair) and compute the field on the result");
      r.field.directions = read_field(options.field_file, r.mesh);
      r.field.singularities = cross_field_singularities(r.mesh, topo, r.field.directions);
    } else {
      r.field = compute_cross_field(r.mesh, topo, options.field);
    }
  }
  r.info = r.repair.after.faces ? r.repair.after : mesh_info(r.mesh);
  r.stages = log.times();
  return r;
}

int FieldResult::index_quarters() const {
  int sum = 0;
  for (const Singularity& s : field.singularities) sum += s.index_quarters;
  return sum;
}

Json FieldResult::to_json() const {
  std::map<int, int> by_index;
  for (const Singularity& s : field.singularities) ++by_index[s.index_quarters];
  Json counts = Json::object();
  for (const auto& [q, n] : by_index) counts[std::to_string(q) + "/4"] = n;
  const int sum = index_quarters();
  Json j;
  j["repair"] = fabkit::to_json(repair);
  j["faces"] = mesh.num_faces();
  j["singularities"] = field.singularities.size();
  j["singularities_by_index"] = counts;
  j["index_sum"] = sum / 4.0;
  j["euler_characteristic"] = info.euler_characteristic;
  j["poincare_hopf_holds"] = info.watertight ? Json(sum == 4 * info.euler_characteristic) : Json(nullptr);
  return j;
}

std::string FieldResult::summary() const {
  return std::to_string(field.singularities.size()) + " singularities, index sum " +
         std::to_string(index_quarters() / 4.0) + " (Euler characteristic " +
         std::to_string(info.euler_characteristic) + ")";
}

GlbScene field_preview(const FieldResult& result, int max_glyphs) {
  const Mesh& mesh = result.mesh;
  GlbScene scene;
  scene.parts.push_back({mesh, {}, {}, {0.85f, 0.85f, 0.8f}, "mesh"});
  const double h = 0.4 * mean_edge_length(mesh);
  const int stride = std::max(1, mesh.num_faces() / std::max(1, max_glyphs));
  GlbScene::Lines arms;
  arms.name = "cross field";
  arms.color = {0.1f, 0.1f, 0.1f};
  for (int f = 0; f < mesh.num_faces(); f += stride) {
    const Vec3 c = face_centroid(mesh, f);
    const Vec3 d = result.field.directions[f];
    const Vec3 e = face_normal(mesh, f).cross(d);
    arms.polylines.push_back({c - h * d, c + h * d});
    arms.polylines.push_back({c - h * e, c + h * e});
  }
  scene.lines.push_back(std::move(arms));
  GlbScene::Lines positive, negative;
  positive.name = "singularities +";
  positive.color = {0.9f, 0.1f, 0.1f};
  negative.name = "singularities -";
  negative.color = {0.1f, 0.2f, 0.9f};
  for (const Singularity& s : result.field.singularities) {
    const Vec3 p = mesh.positions[s.vertex];
    auto& set = s.index_quarters > 0 ? positive : negative;
    for (int a = 0; a < 3; ++a) {
      Vec3 d = Vec3::Zero();
      d[a] = 2.0 * h;
      set.polylines.push_back({p - d, p + d});
    }
  }
  scene.lines.push_back(std::move(positive));
  scene.lines.push_back(std::move(negative));
  return scene;
}

}  // namespace fabkit
