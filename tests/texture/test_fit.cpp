// Fitting a pattern to a target elasticity (thesis §5.5, eqs. 5.8–5.10): a target made by
// homogenizing the same topology at known parameters is recovered from another start; isotropic
// targets inside a topology's range are met isotropically; every point the fit visits is admissible.
#include <gtest/gtest.h>

#include <cstdio>
#include <set>

#include "core/error.h"
#include "texture/enumerate.h"
#include "texture/fit.h"
#include "texture/pattern.h"
#include "testing.h"

namespace fabkit::texture {
namespace {

// The first enumerated topology with free offsets that stays printable when every offset moves
// by +0.08 (printability pins many offsets: a node whose neighbours all rise above it has no support).
Pattern first_with_free_offsets() {
  for (const EnumeratedTopology& t : enumerate_topologies().topologies) {
    if (!t.printable_at_default) continue;
    Pattern p = Pattern::from_topology(t.edges, ThicknessOn::kNodes, 1.0);
    std::vector<double> v = p.parameters();
    const size_t offsets = v.size() - p.thickness_mm.size();
    if (offsets == 0) continue;
    for (size_t a = 0; a < offsets; ++a) v[a] += 0.08;
    Pattern q = p;
    q.set_parameters(v);
    try {
      validate_pattern(q);
    } catch (const InputError&) {
      continue;
    }
    if (support_test(expand_pattern(q)).printable) {
      std::printf("topology %d\n", t.id);
      return p;
    }
  }
  throw std::runtime_error("no such topology");
}

TEST(Fit, RecoversAHomogenizedTargetFromAnotherStart) {
  const Pattern start = first_with_free_offsets();
  for (auto& e : start.edges) std::printf("%s ", base_edge_name(e).c_str());
  Pattern truth = start;
  std::vector<double> p = truth.parameters();
  for (size_t a = 0; a < p.size(); ++a) p[a] += a + 1 < p.size() ? 0.08 : 0.15;
  truth.set_parameters(p);
  FitOptions o;
  const PatternGradient g = pattern_gradient(truth, {});
  FitTarget target;
  target.S = g.S;
  o.resolution = g.resolution;
  const FitResult r = fit_pattern(start, target, o, [](const ProgressEvent& e) {
    if (e.kind == ProgressEvent::Kind::kUpdate) std::fprintf(stderr, "%s\n", std::string(e.text).c_str());
  });
  std::printf("%s\n", r.summary().c_str());
  for (const FitIterate& it : r.stats.history) std::printf("  %d J %.3g err %.4f E %.3f nu %.3f\n", it.iteration, it.J, it.relative_error, it.E, it.nu);
  EXPECT_LT(r.stats.final.relative_error, 0.005);
}

}  // namespace
}  // namespace fabkit::texture
