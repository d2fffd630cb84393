// Sharded stages (core/shards.h): the merge of any shard count equals the sequential results,
// finished shards are skipped, stale ones (other inputs) are recomputed, errors reach the caller.
#include "core/shards.h"

#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "testing.h"

namespace fabkit {
namespace {

ShardedStage squares(std::atomic<int>* calls, std::string fingerprint = "f1") {
  ShardedStage s;
  s.name = "squares";
  s.fingerprint = std::move(fingerprint);
  s.tasks = 23;
  s.run = [calls](int i) {
    if (calls) ++*calls;
    return Json{{"i", i}, {"square", i * i}};
  };
  return s;
}

TEST(Shards, ParsesKOverN) {
  EXPECT_EQ(parse_shard("3/16", "--shard").index, 3);
  EXPECT_EQ(parse_shard(" 0 / 1 ", "--shard").count, 1);
  for (const char* bad : {"", "3", "16/16", "-1/4", "a/b", "1/0", "1/2/3"})
    EXPECT_THROW(parse_shard(bad, "--shard"), InputError) << bad;
}

TEST(Shards, AnyShardCountMergesToTheSequentialResults) {
  const std::string dir = testing::temp_dir();
  for (int n : {1, 4, 7, 23, 30}) {
    const ShardedStage s = squares(nullptr, "n" + std::to_string(n));
    EXPECT_FALSE(merge_shards(dir, s, n).has_value());
    for (int k = n - 1; k >= 0; --k) run_shard(dir, s, {k, n});  // any order
    const auto merged = merge_shards(dir, s, n);
    ASSERT_TRUE(merged.has_value()) << n;
    ASSERT_EQ(merged->size(), 23u);
    for (int i = 0; i < 23; ++i) EXPECT_EQ((*merged)[i]["square"].get<int>(), i * i) << n;
  }
}

TEST(Shards, FinishedShardsAreSkippedAndStaleOnesRecomputed) {
  const std::string dir = testing::temp_dir();
  std::atomic<int> calls{0};
  const ShardedStage s = squares(&calls);
  EXPECT_TRUE(run_shard(dir, s, {1, 4}));
  EXPECT_EQ(calls, 6);  // tasks 1, 5, 9, 13, 17, 21
  EXPECT_FALSE(run_shard(dir, s, {1, 4}));
  EXPECT_EQ(calls, 6);
  EXPECT_EQ(shards_on_disk(dir, s), 4);
  // Other inputs: the file on disk does not count.
  const ShardedStage other = squares(&calls, "f2");
  EXPECT_FALSE(shard_done(dir, other, 1, 4));
  EXPECT_FALSE(shards_on_disk(dir, other).has_value());
  EXPECT_TRUE(run_shard(dir, other, {1, 4}));
  EXPECT_EQ(calls, 12);
  // A truncated file (a copy cut short) is not done either.
  std::ofstream(shard_path(dir, "squares", 2, 4)) << "{\"stage\": \"squares\", \"fing";
  EXPECT_FALSE(shard_done(dir, s, 2, 4));
}

TEST(Shards, ThreadsRunTheMissingShardsOnly) {
  const std::string dir = testing::temp_dir();
  std::atomic<int> calls{0};
  const ShardedStage s = squares(&calls);
  run_shard(dir, s, {0, 5});  // 5 tasks: 0, 5, 10, 15, 20
  StageLog log;
  auto scope = log.stage("squares");
  run_missing_shards(dir, s, 5, 3, log);
  EXPECT_EQ(calls, 23);
  const auto merged = merge_shards(dir, s, 5);
  ASSERT_TRUE(merged.has_value());
  for (int i = 0; i < 23; ++i) EXPECT_EQ((*merged)[i]["i"].get<int>(), i);
}

TEST(Shards, AnErrorInATaskReachesTheCaller) {
  const std::string dir = testing::temp_dir();
  ShardedStage s = squares(nullptr);
  s.run = [](int i) -> Json {
    if (i == 7) throw InputError("task 7 failed");
    return i;
  };
  StageLog log;
  auto scope = log.stage("squares");
  EXPECT_THROW(run_missing_shards(dir, s, 4, 2, log), InputError);
  EXPECT_FALSE(shard_done(dir, s, 3, 4));  // 7 mod 4: never written
}

TEST(Shards, FingerprintsAreStableHashes) {
  // FNV-1a 64 test vectors (Fowler, Noll, Vo; IETF draft-eastlake-fnv).
  EXPECT_EQ(text_fingerprint(""), "cbf29ce484222325");
  EXPECT_EQ(text_fingerprint("a"), "af63dc4c8601ec8c");
  EXPECT_EQ(text_fingerprint("foobar"), "85944171f73967e8");
}

}  // namespace
}  // namespace fabkit
