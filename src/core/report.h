// report.json writer, stage timers, peak memory and progress on stderr. Every command that
// produces results writes one Report (DEVELOPERS.md "report.json that a script can read").
#pragma once

#include <chrono>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/progress.h"

namespace fabkit {

using Json = nlohmann::ordered_json;

//! Progress on stderr: on a terminal one rewritten line with stage, percentage and ETA; otherwise
//! plain lines (stage start, every 10 %, stage end). Silent when quiet.
class Progress {
 public:
  explicit Progress(bool quiet = false);
  void begin_stage(const std::string& name);
  void update(double fraction);  //!< fraction of the current stage in [0, 1]
  //! The same, naming what the stage is doing now ("repair: alpha wrap 50 %").
  void update(double fraction, const std::string& detail);
  void end_stage();
  void abandon_stage();  //!< ends the current stage silently (it failed; the error says why)
  void message(const std::string& line);  //!< a plain informational line (not when quiet)
  bool quiet() const { return quiet_; }
  //! A ProgressCallback that draws a library pipeline's events here (this must outlive it).
  ProgressCallback callback();

 private:
  bool quiet_;
  bool tty_;
  std::string stage_;
  std::string detail_;
  std::chrono::steady_clock::time_point start_;
  int last_decile_ = -1;
};

class Report {
 public:
  //! `command` is the subcommand ("info", "repair", ...); argv is kept verbatim.
  Report(std::string command, int argc, const char* const* argv);

  void set_input(const std::string& path);             //!< records path, size and SHA-256
  Json& parameters() { return json_["parameters"]; }
  Json& results() { return json_["results"]; }

  //! RAII timer: records wall seconds of a stage in stages[] (and drives progress if given).
  class Stage {
   public:
    Stage(Report& report, std::string name, Progress* progress);
    ~Stage();
    Stage(const Stage&) = delete;
    Stage& operator=(const Stage&) = delete;

   private:
    Report& report_;
    std::string name_;
    Progress* progress_;
    std::chrono::steady_clock::time_point start_;
    int exceptions_at_start_;
  };
  Stage stage(const std::string& name, Progress* progress = nullptr) {
    return Stage(*this, name, progress);
  }

  //! Appends the stages a library pipeline timed (its result's `stages`), in order.
  void add_stages(const std::vector<StageTime>& stages);

  //! Fills in total time and peak memory and returns the document.
  const Json& finish();
  //! finish() and write to `path` (pretty-printed). Throws InputError if not writable.
  void write(const std::string& path);

 private:
  Json json_;
  std::chrono::steady_clock::time_point start_;
};

//! fabkit version and git commit it was built from.
std::string fabkit_version();
std::string fabkit_git_commit();
//! Peak resident memory of this process in MiB.
double peak_memory_mib();
//! SHA-256 of a file's bytes, lowercase hex. Throws InputError if unreadable.
std::string sha256_file(const std::string& path);
std::string sha256(const std::string& bytes);

}  // namespace fabkit
