#include "core/shards.h"

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <regex>
#include <sstream>
#include <thread>

#include "core/error.h"
#include "core/io/text_output.h"

namespace fabkit {

namespace fs = std::filesystem;

ShardSpec parse_shard(const std::string& text, const std::string& option) {
  static const std::regex form(R"(\s*(\d{1,6})\s*/\s*(\d{1,6})\s*)");
  std::smatch m;
  if (!std::regex_match(text, m, form))
    throw InputError(option + " '" + text + "': expected K/N with 0 <= K < N (e.g. 3/16)");
  ShardSpec s{std::stoi(m[1]), std::stoi(m[2])};
  if (s.count < 1 || s.index >= s.count)
    throw InputError(option + " '" + text + "': expected K/N with 0 <= K < N (e.g. 3/16)");
  return s;
}

std::string text_fingerprint(const std::string& text) {
  std::uint64_t h = 14695981039346656037ull;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

std::string shard_path(const std::string& dir, const std::string& stage, int k, int n) {
  return (fs::path(dir) / stage / ("shard-" + std::to_string(k) + "-of-" + std::to_string(n) + ".json")).string();
}

namespace {

std::optional<Json> read_shard(const std::string& dir, const ShardedStage& stage, int k, int n) {
  std::ifstream in(shard_path(dir, stage.name, k, n));
  if (!in) return std::nullopt;
  std::stringstream ss;
  ss << in.rdbuf();
  Json j = Json::parse(ss.str(), nullptr, false);
  if (j.is_discarded() || !j.is_object()) return std::nullopt;
  if (j.value("stage", "") != stage.name || j.value("fingerprint", "") != stage.fingerprint ||
      j.value("shard", -1) != k || j.value("shards", -1) != n || j.value("tasks", -1) != stage.tasks ||
      !j.contains("results") || !j["results"].is_array())
    return std::nullopt;
  return j;
}

}  // namespace

bool shard_done(const std::string& dir, const ShardedStage& stage, int k, int n) {
  return read_shard(dir, stage, k, n).has_value();
}

bool run_shard(const std::string& dir, const ShardedStage& stage, ShardSpec shard) {
  if (shard_done(dir, stage, shard.index, shard.count)) return false;
  Json out = Json::object();
  out["stage"] = stage.name;
  out["fingerprint"] = stage.fingerprint;
  out["shard"] = shard.index;
  out["shards"] = shard.count;
  out["tasks"] = stage.tasks;
  Json results = Json::array();
  for (int i = shard.index; i < stage.tasks; i += shard.count) results.push_back({{"task", i}, {"result", stage.run(i)}});
  out["results"] = std::move(results);
  std::error_code ec;
  fs::create_directories(fs::path(dir) / stage.name, ec);
  write_text_file(shard_path(dir, stage.name, shard.index, shard.count), out.dump(1) + "\n");
  return true;
}

std::optional<int> shards_on_disk(const std::string& dir, const ShardedStage& stage) {
  static const std::regex name(R"(shard-(\d+)-of-(\d+)\.json)");
  std::optional<int> found;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(fs::path(dir) / stage.name, ec)) {
    std::smatch m;
    const std::string file = e.path().filename().string();
    if (!std::regex_match(file, m, name)) continue;
    const int k = std::stoi(m[1]), n = std::stoi(m[2]);
    if (k < n && read_shard(dir, stage, k, n) && (!found || n > *found)) found = n;
  }
  return found;
}

void run_missing_shards(const std::string& dir, const ShardedStage& stage, int n, int threads, StageLog& log) {
  std::vector<int> missing;
  for (int k = 0; k < n; ++k)
    if (!shard_done(dir, stage, k, n)) missing.push_back(k);
  const int total = n, done_before = n - static_cast<int>(missing.size());
  std::atomic<int> next{0}, done{0};
  std::atomic<bool> failed{false};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto worker = [&] {
    for (;;) {
      const int i = next.fetch_add(1);
      if (i >= static_cast<int>(missing.size()) || failed) return;
      try {
        run_shard(dir, stage, {missing[i], n});
      } catch (...) {
        std::lock_guard lock(error_mutex);
        if (!error) error = std::current_exception();
        failed = true;
        return;
      }
      ++done;
    }
  };
  std::vector<std::thread> pool;
  const int workers = std::max(1, std::min<int>(threads, static_cast<int>(missing.size())));
  for (int t = 0; t < workers; ++t) pool.emplace_back(worker);
  int reported = -1;
  while (done < static_cast<int>(missing.size()) && !failed) {
    const int d = done;
    if (d != reported) {
      reported = d;
      log.update(static_cast<double>(done_before + d) / total,
                 std::to_string(done_before + d) + " of " + std::to_string(total) + " shards");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
  log.update(1.0, std::to_string(total) + " of " + std::to_string(total) + " shards");
}

std::optional<std::vector<Json>> merge_shards(const std::string& dir, const ShardedStage& stage, int n) {
  std::vector<Json> results(stage.tasks);
  std::vector<bool> seen(stage.tasks, false);
  for (int k = 0; k < n; ++k) {
    std::optional<Json> shard = read_shard(dir, stage, k, n);
    if (!shard) return std::nullopt;
    for (auto& r : (*shard)["results"]) {
      const int i = r.value("task", -1);
      if (i < 0 || i >= stage.tasks || i % n != k || seen[i])
        throw InputError(shard_path(dir, stage.name, k, n) + ": task " + std::to_string(i) + " does not belong here");
      seen[i] = true;
      results[i] = std::move(r["result"]);
    }
  }
  for (int i = 0; i < stage.tasks; ++i)
    if (!seen[i]) throw InputError(shard_path(dir, stage.name, i % n, n) + ": task " + std::to_string(i) + " missing");
  return results;
}

}  // namespace fabkit
