// Deterministic sharded stages: a stage is a fixed list of independent tasks, task i belongs to
// shard i mod N, and each shard writes its results to one file, atomically (write beside, then
// rename), so that shards can run anywhere (threads here, array jobs of a scheduler elsewhere),
// a rerun skips the shards already on disk, and merging gives the same list whatever ran where.
//
// Layout: DIR/STAGE/shard-K-of-N.json = {"stage", "fingerprint", "shard": K, "shards": N,
// "tasks", "results": [{"task": i, "result": ...}, ...]}. The fingerprint names the stage's
// inputs (options and earlier results); a shard file with another fingerprint is stale and is
// neither merged nor skipped over (it is recomputed).
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/progress.h"
#include "core/report.h"

namespace fabkit {

struct ShardSpec {
  int index = 0;  //!< K in 0..N−1
  int count = 1;  //!< N ≥ 1
};

//! Parses "K/N" (0 ≤ K < N); InputError naming `option` otherwise.
ShardSpec parse_shard(const std::string& text, const std::string& option);

struct ShardedStage {
  std::string name;         //!< a folder name
  std::string fingerprint;  //!< hash of everything the results depend on
  int tasks = 0;
  //! Computes task i (0 ≤ i < tasks); must depend only on i and the stage's inputs. Called from
  //! worker threads: it must be thread-safe.
  std::function<Json(int task)> run;
};

//! FNV-1a 64-bit hash of `text`, as 16 hex digits (for fingerprints).
std::string text_fingerprint(const std::string& text);

//! Path of shard K of N of `stage` under `dir`.
std::string shard_path(const std::string& dir, const std::string& stage, int k, int n);

//! Whether shard K of N of `stage` is on disk with the stage's fingerprint.
bool shard_done(const std::string& dir, const ShardedStage& stage, int k, int n);

//! Runs shard K of N (its tasks in order) unless it is done; returns whether it ran.
bool run_shard(const std::string& dir, const ShardedStage& stage, ShardSpec shard);

//! The shard count of the stage's valid files on disk (the largest if several), or nullopt.
std::optional<int> shards_on_disk(const std::string& dir, const ShardedStage& stage);

//! Runs every missing shard of N on `threads` worker threads (the calling thread reports
//! progress through `log`'s current stage: fraction of shards done).
void run_missing_shards(const std::string& dir, const ShardedStage& stage, int n, int threads, StageLog& log);

//! The results of all tasks in task order if all N shards are done, else nullopt.
std::optional<std::vector<Json>> merge_shards(const std::string& dir, const ShardedStage& stage, int n);

}  // namespace fabkit
