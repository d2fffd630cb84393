// Step study for checking shape derivatives by central differences (thesis §5.5): for the example
// patterns and an enumerated topology with free offsets, dC^H/dp from pattern_gradient against
// (C^H(p + h) − C^H(p − h)) / 2h of remeshed cells at the same mesher resolution, for several h.
// Small steps drown in the mesher's jumps (a vertex snapping differently moves C^H a little),
// large ones in curvature. Prints one row per (pattern, parameter, h): the relative Frobenius
// error of each form. Usage: [STUDY_ONLY=NAME] [STUDY_RESOLUTION=N] shape_derivative_study [h ...]
#include <cstdio>
#include <cstdlib>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "texture/enumerate.h"
#include "texture/pattern.h"
#include "texture/pattern_gradient.h"

using namespace fabkit::texture;

int main(int argc, char** argv) {
  std::vector<double> steps;
  for (int i = 1; i < argc; ++i) steps.push_back(std::atof(argv[i]));
  if (steps.empty()) steps = {0.01, 0.02, 0.04, 0.06, 0.08};
  // Bars 1 mm thick (automatic mesher resolution 20, as in the test).
  std::vector<std::pair<std::string, Pattern>> cases = {
      {"cross", Pattern::from_topology({{0, 1}}, ThicknessOn::kNodes, 1.0)},
      {"bcc", Pattern::from_topology({{0, 3}}, ThicknessOn::kNodes, 1.0)}};
  const auto first_with = [&](auto wanted) {
    for (const EnumeratedTopology& t : enumerate_topologies().topologies) {
      std::set<NodeKind> kinds;
      for (int n : t.node_orbits) kinds.insert(base_nodes()[n].kind);
      if (t.printable_at_default && wanted(kinds)) {
        cases.emplace_back("topology " + std::to_string(t.id), Pattern::from_topology(t.edges, ThicknessOn::kNodes, 1.0));
        return;
      }
    }
  };
  first_with([](const auto& k) { return k.count(NodeKind::kEdge) > 0; });
  first_with([](const auto& k) { return k.count(NodeKind::kFace) + k.count(NodeKind::kInterior) > 0; });
  if (const char* only = std::getenv("STUDY_ONLY"))
    std::erase_if(cases, [&](const auto& c) { return c.first != only; });
  std::printf("| pattern | parameter | h | volume form | boundary form (eq. 5.13) | volume form vs (4 D(h/2) − D(h))/3 |\n"
              "|---|---|---:|---:|---:|---:|\n");
  for (const auto& [name, pattern] : cases) {
    PatternGradientOptions o;
    if (const char* r = std::getenv("STUDY_RESOLUTION")) o.resolution = std::atoi(r);
    const PatternGradient base = pattern_gradient(pattern, o);
    PatternGradientOptions b = o;
    b.form = ShapeDerivativeForm::kBoundary;
    b.resolution = base.resolution;
    const PatternGradient boundary = pattern_gradient(pattern, b);
    PatternGradientOptions plain = o;
    plain.resolution = base.resolution;
    plain.derivatives = false;
    const std::vector<double> p0 = pattern.parameters();
    const auto info = pattern.parameter_info();
    for (size_t a = 0; a < p0.size(); ++a) {
      std::map<double, Matrix6d> previous;
      for (double h : steps) {
        Matrix6d side[2];
        for (int s = 0; s < 2; ++s) {
          Pattern moved = pattern;
          std::vector<double> p = p0;
          p[a] += s == 0 ? h : -h;
          moved.set_parameters(p);
          side[s] = pattern_gradient(moved, plain).C;
        }
        const Matrix6d fd = (side[0] - side[1]) / (2 * h);
        // Richardson on the central differences at h and h/2 (when h/2 was run before).
        std::string extrapolated = "";
        if (auto it = previous.find(h / 2); it != previous.end()) {
          const Matrix6d r = (4 * it->second - fd) / 3;
          char b[64];
          std::snprintf(b, sizeof b, "%.2f %%", 100 * (base.dC[a] - r).norm() / r.norm());
          extrapolated = b;
        }
        previous[h] = fd;
        std::printf("| %s | %s | %.3f | %.2f %% | %.2f %% | %s |\n", name.c_str(), info[a].name.c_str(), h,
                    100 * (base.dC[a] - fd).norm() / fd.norm(), 100 * (boundary.dC[a] - fd).norm() / fd.norm(),
                    extrapolated.c_str());
        std::fflush(stdout);
      }
    }
  }
  return 0;
}
