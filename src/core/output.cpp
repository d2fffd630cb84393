#include "core/output.h"

#include <unistd.h>

#include <cstdlib>

#include "core/error.h"

namespace fs = std::filesystem;

namespace fabkit {

namespace {

fs::path checked_parent(const fs::path& target) {
  fs::path parent = target.parent_path();
  if (parent.empty()) parent = ".";
  std::error_code ec;
  if (!fs::is_directory(parent, ec))
    throw InputError(target.string() + ": cannot write output (folder '" + parent.string() + "' does not exist)");
  if (access(parent.c_str(), W_OK) != 0)
    throw InputError(target.string() + ": cannot write output (folder '" + parent.string() + "' is not writable)");
  return parent;
}

}  // namespace

OutputDir::OutputDir(const std::string& target) : target_(fs::path(target).lexically_normal()) {
  if (target_.filename().empty()) target_ = target_.parent_path();
  const fs::path parent = checked_parent(target_);
  std::string tmpl = (parent / ("." + target_.filename().string() + ".tmp-XXXXXX")).string();
  if (!mkdtemp(tmpl.data())) throw InputError(target + ": cannot create a temporary output folder");
  temp_ = tmpl;
}

OutputDir::~OutputDir() {
  if (!committed_) {
    std::error_code ec;
    fs::remove_all(temp_, ec);
  }
}

std::string OutputDir::file(const std::string& name) const {
  const fs::path p = temp_ / name;
  fs::create_directories(p.parent_path());
  return p.string();
}

void OutputDir::commit() {
  std::error_code ec;
  if (fs::exists(target_, ec)) {
    if (!fs::is_directory(target_))
      throw InputError(target_.string() + ": exists and is not a folder; choose another output");
    fs::remove_all(target_, ec);
    if (ec) throw InputError(target_.string() + ": cannot replace the existing folder: " + ec.message());
  }
  fs::rename(temp_, target_, ec);
  if (ec) throw InputError(target_.string() + ": cannot move output into place: " + ec.message());
  committed_ = true;
}

OutputFile::OutputFile(const std::string& target) : target_(target) {
  const fs::path parent = checked_parent(target_);
  // Keep the extension last so writers that dispatch on it still work.
  std::string tmpl = (parent / ("." + target_.stem().string() + ".tmp-XXXXXX")).string();
  const int fd = mkstemp(tmpl.data());
  if (fd < 0) throw InputError(target + ": cannot create a temporary output file");
  close(fd);
  const fs::path placeholder = tmpl;
  temp_ = placeholder.string() + target_.extension().string();
  std::error_code ec;
  fs::rename(placeholder, temp_, ec);
  if (ec) {
    fs::remove(placeholder, ec);
    throw InputError(target + ": cannot create a temporary output file");
  }
}

OutputFile::~OutputFile() {
  if (!committed_) {
    std::error_code ec;
    fs::remove(temp_, ec);
  }
}

void OutputFile::commit() {
  std::error_code ec;
  fs::rename(temp_, target_, ec);
  if (ec) throw InputError(target_.string() + ": cannot move output into place: " + ec.message());
  committed_ = true;
}

}  // namespace fabkit
