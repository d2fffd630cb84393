// joinery::build and its options (joinery/pipeline.h): option validation, the acyclicity check
// that report.json's `acyclic` comes from, and one run of the waffle baseline on a procedural box
// whose pieces can be counted by hand.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/error.h"
#include "core/shapes.h"
#include "joinery/pipeline.h"

namespace fabkit::joinery {
namespace {

Structure chain(int n, const std::vector<std::pair<int, int>>& plugs) {
  Structure s;
  for (int i = 0; i < n; ++i) {
    Slice sl;
    sl.id = i;
    s.slices.push_back(sl);
  }
  for (const auto& [a, b] : plugs) {
    Joint j;
    j.a = a;
    j.b = b;
    s.joints.push_back(j);
  }
  return s;
}

TEST(JoineryPipeline, AcyclicOnlyWithoutADirectedCycle) {
  EXPECT_TRUE(plugs_onto_acyclic(chain(4, {{1, 0}, {2, 1}, {3, 2}, {3, 0}})));
  EXPECT_TRUE(plugs_onto_acyclic(chain(3, {})));
  EXPECT_FALSE(plugs_onto_acyclic(chain(3, {{0, 1}, {1, 2}, {2, 0}})));
  EXPECT_FALSE(plugs_onto_acyclic(chain(4, {{1, 0}, {2, 3}, {3, 2}})));  // a 2-cycle beside a tree
  EXPECT_FALSE(plugs_onto_acyclic(chain(2, {{1, 1}})));
}

TEST(JoineryPipeline, OptionsOutOfRangeAreInputErrorsNamingTheOption) {
  const auto refused = [](auto change, const std::string& option) {
    JoineryOptions o;
    change(o);
    try {
      o.validate();
      ADD_FAILURE() << option << " accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()).rfind(option, 0), 0u) << e.what();
    }
  };
  refused([](JoineryOptions& o) { o.thickness_mm = 0; }, "--thickness:");
  refused([](JoineryOptions& o) { o.kerf_mm = 3; }, "--kerf:");
  refused([](JoineryOptions& o) { o.kerf_mm = -0.1; }, "--kerf:");
  refused([](JoineryOptions& o) { o.radius = 0.6; }, "--radius:");
  refused([](JoineryOptions& o) { o.sheet_height_mm = 0; }, "--sheet:");
  refused([](JoineryOptions& o) { o.spacing_mm = -1; }, "--spacing:");
  refused([](JoineryOptions& o) { o.depth_mm = 2; }, "--depth:");  // not deeper than the 3 mm sheet
  refused([](JoineryOptions& o) { o.delta_deg = 120; }, "--delta:");
  refused([](JoineryOptions& o) { o.size_mm = -5; }, "--size:");
  refused(
      [](JoineryOptions& o) {
        o.method = Method::kWaffle;
        o.sinks = {1};
      },
      "--field, --sink and --split apply to --method field only");
  EXPECT_THROW(parse_method("ribbons"), InputError);
  EXPECT_NO_THROW(JoineryOptions{}.validate());
}

// A 400 × 200 × 100 mm box: waffle slices 5 % of the diagonal (22.9 mm) apart, x = const and
// y = const, each a full rectangle; every x slice crosses every y slice once.
TEST(JoineryPipeline, WaffleBoxHasOnePiecePerSliceAndAJointPerCrossing) {
  Mesh box = shapes::cube(1.0, 2);
  for (Vec3& p : box.positions) p = p.cwiseProduct(Vec3(400, 200, 100));
  JoineryOptions o;
  o.method = Method::kWaffle;
  o.size_mm = 0;  // as given
  o.sheet_width_mm = 1000;
  o.sheet_height_mm = 1000;
  std::vector<std::string> stages;
  const JoineryResult r = build(box, o, [&stages](const ProgressEvent& e) {
    if (e.kind == ProgressEvent::Kind::kBeginStage) stages.emplace_back(e.stage);
  });
  EXPECT_EQ(stages, (std::vector<std::string>{"validate", "slices", "insertions", "parts", "sheets"}));
  ASSERT_EQ(r.stages.size(), stages.size());
  const double r_mm = 0.05 * std::sqrt(400.0 * 400 + 200 * 200 + 100 * 100);
  EXPECT_NEAR(r.radius_mm, r_mm, 1e-9);
  // As many slices as fit r apart across each side, centred on the box.
  const int nx = static_cast<int>(std::floor(400.0 / r_mm)), ny = static_cast<int>(std::floor(200.0 / r_mm));
  ASSERT_EQ(nx, 17);  // r = 22.9 mm
  ASSERT_EQ(ny, 8);
  EXPECT_EQ(r.stats.slices, nx + ny);
  EXPECT_EQ(r.stats.pieces, nx + ny);
  EXPECT_EQ(r.stats.joints, nx * ny);
  EXPECT_TRUE(r.stats.connected());
  EXPECT_TRUE(r.stats.acyclic);
  EXPECT_EQ(r.stats.blocked_insertions, 0);
  EXPECT_EQ(r.stats.perfect_fits_after, nx + ny);  // all joints of a piece are parallel (vertical)
  EXPECT_FALSE(r.stats.field.has_value());
  // The order is a permutation of the pieces, each step plugging only onto earlier ones.
  std::vector<int> order = r.order;
  std::sort(order.begin(), order.end());
  std::vector<int> all(r.stats.pieces);
  std::iota(all.begin(), all.end(), 0);
  EXPECT_EQ(order, all);
  ASSERT_EQ(r.steps.size(), static_cast<size_t>(r.stats.pieces));
  for (const AssemblyStep& step : r.steps)
    for (int onto : step.plugs_onto) EXPECT_LT(onto, step.step);
  const Json j = r.to_json();
  EXPECT_EQ(j["stats"]["pieces"], r.stats.pieces);
  EXPECT_EQ(j["stats"]["method"], "waffle");
  EXPECT_TRUE(j["collisions"].is_array());
}

}  // namespace
}  // namespace fabkit::joinery
