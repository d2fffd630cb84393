#include "core/output.h"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <thread>
#include <vector>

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

// 8 hex digits of FNV-1a over the host name: temporary outputs of another machine sharing the
// folder (a network file system) are never taken for stale ones of this host.
const std::string& host_tag() {
  static const std::string tag = [] {
    char name[256] = {};
    gethostname(name, sizeof name - 1);
    std::uint32_t h = 2166136261u;
    for (const char* c = name; *c; ++c) h = (h ^ static_cast<unsigned char>(*c)) * 16777619u;
    char hex[9];
    std::snprintf(hex, sizeof hex, "%08x", h);
    return std::string(hex);
  }();
  return tag;
}

// ".NAME.tmp-PID-HOST-" for a target NAME: the part of a temporary name before mkdtemp's XXXXXX.
std::string temp_prefix(const std::string& name) {
  return "." + name + ".tmp-" + std::to_string(getpid()) + "-" + host_tag() + "-";
}

// The temporary outputs alive in this process, for the signal watcher. Never destroyed, so that a
// signal during the static destructors at exit still finds them.
struct LiveOutputs {
  std::mutex mutex;
  std::vector<fs::path> paths;
};
LiveOutputs& live() {
  static LiveOutputs* outputs = new LiveOutputs;
  return *outputs;
}

void register_live(const fs::path& p) {
  std::lock_guard<std::mutex> lock(live().mutex);
  live().paths.push_back(p);
}

void unregister_live(const fs::path& p) {
  std::lock_guard<std::mutex> lock(live().mutex);
  auto& paths = live().paths;
  for (auto it = paths.begin(); it != paths.end(); ++it)
    if (*it == p) {
      paths.erase(it);
      return;
    }
}

int g_signal_pipe[2] = {-1, -1};

extern "C" void on_signal(int sig) {
  const unsigned char byte = static_cast<unsigned char>(sig);
  const int saved = errno;
  if (write(g_signal_pipe[1], &byte, 1) < 0) _exit(128 + sig);
  errno = saved;
}

// Waits for a signal's byte, removes the unfinished outputs, and ends the process by that signal
// (default action), so a shell sees it killed by SIGINT and stops a loop as it would for any
// program; the exit status is 128 + the signal's number.
void watch_signals() {
  unsigned char sig = 0;
  for (;;) {
    const ssize_t n = read(g_signal_pipe[0], &sig, 1);
    if (n == 1) break;
    if (n < 0 && errno == EINTR) continue;
    return;  // the pipe failed: no cleanup to offer
  }
  std::lock_guard<std::mutex> lock(live().mutex);
  int removed = 0;
  for (const fs::path& p : live().paths) {
    std::error_code ec;
    removed += fs::remove_all(p, ec) > 0;
  }
  std::fprintf(stderr, "\nfabkit: interrupted (signal %d); removed %d unfinished output(s)\n", sig, removed);
  std::fflush(stderr);
  struct sigaction action = {};
  action.sa_handler = SIG_DFL;
  sigemptyset(&action.sa_mask);
  sigaction(sig, &action, nullptr);
  kill(getpid(), sig);
  _exit(128 + sig);  // not reached unless the signal is blocked
}

}  // namespace

int remove_stale_outputs(const fs::path& folder) {
  const std::string tag = "-" + host_tag() + "-";
  int removed = 0;
  std::error_code ec;
  for (const fs::directory_entry& entry : fs::directory_iterator(folder, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.empty() || name[0] != '.') continue;
    const size_t at = name.rfind(".tmp-");
    if (at == std::string::npos) continue;
    // .NAME.tmp-PID-HOST-XXXXXX, optionally followed by the target's extension
    size_t pos = at + 5, digits = 0;
    long pid = 0;
    while (pos < name.size() && name[pos] >= '0' && name[pos] <= '9' && digits < 10) {
      pid = 10 * pid + (name[pos++] - '0');
      ++digits;
    }
    if (digits == 0 || name.compare(pos, tag.size(), tag) != 0 || name.size() < pos + tag.size() + 6) continue;
    if (pid <= 0 || pid == getpid() || kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue;
    std::error_code rm;
    removed += fs::remove_all(entry.path(), rm) > 0;
  }
  return removed;
}

void remove_outputs_on_signals() {
  static std::once_flag once;
  std::call_once(once, [] {
    if (pipe2(g_signal_pipe, O_CLOEXEC) != 0) return;
    std::thread(watch_signals).detach();
    struct sigaction action = {};
    action.sa_handler = on_signal;
    sigemptyset(&action.sa_mask);
    action.sa_flags = SA_RESTART;
    for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
      // A signal the parent set to be ignored (nohup, a background job of a script) stays ignored.
      struct sigaction previous = {};
      if (sigaction(sig, nullptr, &previous) == 0 && previous.sa_handler == SIG_IGN) continue;
      sigaction(sig, &action, nullptr);
    }
  });
}

OutputDir::OutputDir(const std::string& target) : target_(fs::path(target).lexically_normal()) {
  if (target_.filename().empty()) target_ = target_.parent_path();
  const fs::path parent = checked_parent(target_);
  remove_stale_outputs(parent);
  std::string tmpl = (parent / (temp_prefix(target_.filename().string()) + "XXXXXX")).string();
  if (!mkdtemp(tmpl.data())) throw InputError(target + ": cannot create a temporary output folder");
  temp_ = tmpl;
  register_live(temp_);
}

OutputDir::~OutputDir() {
  if (!committed_) {
    std::error_code ec;
    fs::remove_all(temp_, ec);
    unregister_live(temp_);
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
  unregister_live(temp_);
  committed_ = true;
}

OutputFile::OutputFile(const std::string& target) : target_(target) {
  const fs::path parent = checked_parent(target_);
  remove_stale_outputs(parent);
  // Keep the extension last so writers that dispatch on it still work.
  std::string tmpl = (parent / (temp_prefix(target_.stem().string()) + "XXXXXX")).string();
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
  register_live(temp_);
}

OutputFile::~OutputFile() {
  if (!committed_) {
    std::error_code ec;
    fs::remove(temp_, ec);
    unregister_live(temp_);
  }
}

void OutputFile::commit() {
  std::error_code ec;
  fs::rename(temp_, target_, ec);
  if (ec) throw InputError(target_.string() + ": cannot move output into place: " + ec.message());
  unregister_live(temp_);
  committed_ = true;
}

}  // namespace fabkit
