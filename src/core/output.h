// All-or-nothing outputs: everything is written into a temporary folder beside the target and
// renamed into place by commit(); a run that fails leaves nothing half-written (ARCHITECTURE.md).
#pragma once

#include <filesystem>
#include <string>

namespace fabkit {

class OutputDir {
 public:
  //! Prepares a temporary folder next to `target`. Throws InputError if the parent folder is
  //! missing or not writable.
  explicit OutputDir(const std::string& target);
  ~OutputDir();  //!< removes the temporary folder unless committed
  OutputDir(const OutputDir&) = delete;
  OutputDir& operator=(const OutputDir&) = delete;

  //! Path of `name` inside the temporary folder (sub-folders are created).
  std::string file(const std::string& name) const;
  //! Replaces `target` (if it exists) by the temporary folder.
  void commit();
  const std::filesystem::path& target() const { return target_; }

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

}  // namespace fabkit
