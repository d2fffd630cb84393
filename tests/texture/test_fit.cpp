// Fitting a pattern to a target elasticity (thesis §5.5, eqs. 5.8–5.10): a target made by
// homogenizing the same topology at known parameters is recovered from another start; isotropic
// targets inside a topology's range are met isotropically; every point the fit visits is admissible.
#include <gtest/gtest.h>

#include <cstdio>
#include <set>

#include "core/error.h"
#include "texture/enumerate.h"
#include "texture/fit.h"
#include "texture/fit_two_level.h"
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

TEST(Fit, MeetsIsotropicTargetsInsideATopologysRange) {
  // Thesis §5.3 step 5 / §5.5: from a nearly isotropic point (A = 0.93) of topology E1-T0, E4-T0
  // (enumerated topology 73), isotropic targets nearby are met with A within [0.95, 1.05] and
  // ‖S^H − S*‖_F / ‖S*‖_F ≤ 2 %, the library's criteria.
  Pattern start = Pattern::from_topology({{5, 14}, {8, 14}}, ThicknessOn::kNodes, 0.5);
  start.set_parameters({0.85, 0.65, 0.15, 0.55, 0.15, 0.3, 0.7, 1.0});
  for (const auto& [E, nu] : std::vector<std::pair<double, double>>{{8.0, 0.27}, {11.0, 0.25}}) {
    FitOptions o;
    o.resolution = 12;
    o.max_iterations = 15;
    const FitTarget target = FitTarget::isotropic(E, nu);
    const FitResult r = fit_pattern(start, target, o);
    std::printf("E %.3g nu %.3g: %s\n", E, nu, r.summary().c_str());
    EXPECT_TRUE(r.stats.reached);
    EXPECT_LE(r.stats.final.relative_error, 0.02);
    EXPECT_NEAR(r.stats.final.anisotropy, 1.0, 0.05);
    EXPECT_NEAR(r.stats.final.E, E, 0.03 * E);
    EXPECT_NEAR(r.stats.final.nu, nu, 0.02);
  }
}

TEST(Fit, TwoLevelFitLandsOnTheTargetAtTheFineResolution) {
  // The target is S^H at resolution 20 of known parameters; the fit runs on resolution-12 meshes,
  // whose C^H differs by ~0.8 %. The bias correction of fit_two_level.h brings the fine S^H
  // closer (the floor is the meshes' own noise: C^H jumps a little where the stuffing changes);
  // without it (corrections = 0) the result keeps the coarse mesh's bias.
  Pattern start = Pattern::from_topology({{5, 14}, {8, 14}}, ThicknessOn::kNodes, 0.5);
  start.set_parameters({0.85, 0.65, 0.15, 0.55, 0.15, 0.3, 0.7, 1.0});
  Pattern truth = start;
  truth.set_parameters({0.85, 0.65, 0.15, 0.55, 0.15, 0.36, 0.8, 0.9});
  PatternGradientOptions g;
  g.resolution = 20;
  g.derivatives = false;
  FitTarget target;
  target.S = pattern_gradient(truth, g).S;
  TwoLevelFitOptions o;
  o.fit.max_iterations = 15;
  o.fit.tolerance = 0.003;
  o.coarse_resolution = 12;
  o.fine_resolution = 20;
  o.isotropic = false;
  o.corrections = 0;
  const TwoLevelFitResult plain = fit_two_level(start, target, o);
  o.corrections = 2;
  const TwoLevelFitResult corrected = fit_two_level(start, target, o);
  std::printf("fine error: plain %.3f %%, corrected %.3f %% after %d corrections\n", 100 * plain.fine.relative_error,
              100 * corrected.fine.relative_error, corrected.corrections);
  EXPECT_EQ(corrected.fine_resolution, 20);
  EXPECT_GE(corrected.fine_evaluations, 1);
  EXPECT_GT(plain.fine.relative_error, 0.003);
  EXPECT_GE(corrected.corrections, 1);
  EXPECT_LT(corrected.fine.relative_error, 0.9 * plain.fine.relative_error);
  EXPECT_LT(corrected.fine.relative_error, plain.fine.relative_error);
}

}  // namespace
}  // namespace fabkit::texture
