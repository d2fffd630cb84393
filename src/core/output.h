// All-or-nothing outputs: everything is written into a temporary folder beside the target and
// renamed into place by commit(); a run that fails leaves nothing half-written (ARCHITECTURE.md).
// A run interrupted by a signal removes its temporary outputs (remove_outputs_on_signals), and
// the temporary outputs of runs that died without cleaning up (killed, power loss) are removed by
// the next run that writes into the same folder.
#pragma once

#include <filesystem>
#include <string>

namespace fabkit {

class OutputDir {
 public:
  //! Prepares a temporary folder next to `target` (".NAME.tmp-PID-HOST-XXXXXX": the process id
  //! and a hash of the host name tell whose it is), after removing the stale ones of dead
  //! processes of this host there. Throws InputError if the parent folder is missing or not
  //! writable.
  explicit OutputDir(const std::string& target);
  ~OutputDir();  //!< removes the temporary folder unless committed
  OutputDir(const OutputDir&) = delete;
  OutputDir& operator=(const OutputDir&) = delete;

  //! Path of `name` inside the temporary folder (sub-folders are created).
  std::string file(const std::string& name) const;
  //! Replaces `target` (if it exists) by the temporary folder.
  void commit();
  const std::filesystem::path& target() const { return target_; }
  const std::filesystem::path& temp_path() const { return temp_; }

 private:
  std::filesystem::path target_;
  std::filesystem::path temp_;
  bool committed_ = false;
};

//! The same for a single file: write to temp_path(), then commit() renames it to `target`.
class OutputFile {
 public:
  explicit OutputFile(const std::string& target);
  ~OutputFile();
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;
  //! A temporary path with the same extension as the target, in the same folder.
  std::string temp_path() const { return temp_.string(); }
  void commit();

 private:
  std::filesystem::path target_;
  std::filesystem::path temp_;
  bool committed_ = false;
};

//! For programs (the CLI calls it first thing): on SIGINT, SIGTERM or SIGHUP, every temporary
//! output of this process that is not committed yet is removed, one line goes to stderr, and the
//! process ends by that signal (status 128 + its number in a shell). The handler only writes to a
//! pipe; a watcher thread does the removal. Signals the parent set to be ignored (nohup) stay
//! ignored. Calling it again does nothing.
void remove_outputs_on_signals();

//! Removes, in `folder`, the temporary outputs (".NAME.tmp-PID-HOST-XXXXXX[.ext]") that processes
//! of this host left behind and that no longer run. Returns how many it removed.
int remove_stale_outputs(const std::filesystem::path& folder);

}  // namespace fabkit
