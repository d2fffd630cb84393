#include "core/report.h"

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <exception>
#include <iostream>
#include <sstream>

#include "core/error.h"
#include "core/sparse.h"

namespace fabkit {


double peak_memory_mib() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;  // ru_maxrss is KiB on Linux
}

// ---- SHA-256 (FIPS 180-4) ----
namespace {

class Sha256 {
 public:
  void update(const unsigned char* data, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) {
      buffer_[fill_++] = data[i];
      if (fill_ == 64) {
        block(buffer_.data());
        fill_ = 0;
      }
    }
    length_ += n;
  }
  std::string hex() {
    const std::uint64_t bits = length_ * 8;
    const unsigned char pad = 0x80;
    update(&pad, 1);
    const unsigned char zero = 0;
    while (fill_ != 56) update(&zero, 1);
    unsigned char len[8];
    for (int i = 0; i < 8; ++i) len[i] = static_cast<unsigned char>(bits >> (56 - 8 * i));
    update(len, 8);
    std::string out;
    char buf[9];
    for (std::uint32_t v : h_) {
      std::snprintf(buf, sizeof buf, "%08x", v);
      out += buf;
    }
    return out;
  }

 private:
  static std::uint32_t rotr(std::uint32_t x, int n) { return (x >> n) | (x << (32 - n)); }
  void block(const unsigned char* p) {
    static constexpr std::uint32_t k[64] = {
        0x428a2f98, 0x71374491, 0xb5c0fbcf, 0xe9b5dba5, 0x3956c25b, 0x59f111f1, 0x923f82a4, 0xab1c5ed5,
        0xd807aa98, 0x12835b01, 0x243185be, 0x550c7dc3, 0x72be5d74, 0x80deb1fe, 0x9bdc06a7, 0xc19bf174,
        0xe49b69c1, 0xefbe4786, 0x0fc19dc6, 0x240ca1cc, 0x2de92c6f, 0x4a7484aa, 0x5cb0a9dc, 0x76f988da,
        0x983e5152, 0xa831c66d, 0xb00327c8, 0xbf597fc7, 0xc6e00bf3, 0xd5a79147, 0x06ca6351, 0x14292967,
        0x27b70a85, 0x2e1b2138, 0x4d2c6dfc, 0x53380d13, 0x650a7354, 0x766a0abb, 0x81c2c92e, 0x92722c85,
        0xa2bfe8a1, 0xa81a664b, 0xc24b8b70, 0xc76c51a3, 0xd192e819, 0xd6990624, 0xf40e3585, 0x106aa070,
        0x19a4c116, 0x1e376c08, 0x2748774c, 0x34b0bcb5, 0x391c0cb3, 0x4ed8aa4a, 0x5b9cca4f, 0x682e6ff3,
        0x748f82ee, 0x78a5636f, 0x84c87814, 0x8cc70208, 0x90befffa, 0xa4506ceb, 0xbef9a3f7, 0xc67178f2};
    std::uint32_t w[64];
    for (int i = 0; i < 16; ++i)
      w[i] = (std::uint32_t(p[4 * i]) << 24) | (std::uint32_t(p[4 * i + 1]) << 16) |
             (std::uint32_t(p[4 * i + 2]) << 8) | std::uint32_t(p[4 * i + 3]);
    for (int i = 16; i < 64; ++i) {
      const std::uint32_t s0 = rotr(w[i - 15], 7) ^ rotr(w[i - 15], 18) ^ (w[i - 15] >> 3);
      const std::uint32_t s1 = rotr(w[i - 2], 17) ^ rotr(w[i - 2], 19) ^ (w[i - 2] >> 10);
      w[i] = w[i - 16] + s0 + w[i - 7] + s1;
    }
    std::uint32_t a = h_[0], b = h_[1], c = h_[2], d = h_[3], e = h_[4], f = h_[5], g = h_[6], h = h_[7];
    for (int i = 0; i < 64; ++i) {
      const std::uint32_t s1 = rotr(e, 6) ^ rotr(e, 11) ^ rotr(e, 25);
      const std::uint32_t ch = (e & f) ^ (~e & g);
      const std::uint32_t t1 = h + s1 + ch + k[i] + w[i];
      const std::uint32_t s0 = rotr(a, 2) ^ rotr(a, 13) ^ rotr(a, 22);
      const std::uint32_t mj = (a & b) ^ (a & c) ^ (b & c);
      const std::uint32_t t2 = s0 + mj;
      h = g; g = f; f = e; e = d + t1; d = c; c = b; b = a; a = t1 + t2;
    }
    h_[0] += a; h_[1] += b; h_[2] += c; h_[3] += d; h_[4] += e; h_[5] += f; h_[6] += g; h_[7] += h;
  }

  std::array<std::uint32_t, 8> h_ = {0x6a09e667, 0xbb67ae85, 0x3c6ef372, 0xa54ff53a,
                                     0x510e527f, 0x9b05688c, 0x1f83d9ab, 0x5be0cd19};
  std::array<unsigned char, 64> buffer_{};
  std::size_t fill_ = 0;
  std::uint64_t length_ = 0;
};

}  // namespace

std::string sha256(const std::string& bytes) {
  Sha256 s;
  s.update(reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size());
  return s.hex();
}

std::string sha256_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open file");
  Sha256 s;
  std::array<char, 1 << 16> buf;
  while (in) {
    in.read(buf.data(), buf.size());
    s.update(reinterpret_cast<const unsigned char*>(buf.data()), static_cast<std::size_t>(in.gcount()));
  }
  return s.hex();
}

// ---- Progress ----
Progress::Progress(bool quiet) : quiet_(quiet), tty_(isatty(STDERR_FILENO) != 0) {}

void Progress::begin_stage(const std::string& name) {
  stage_ = name;
  detail_.clear();
  start_ = std::chrono::steady_clock::now();
  last_decile_ = -1;
  if (quiet_) return;
  if (tty_) std::cerr << "\r\033[K" << name << " ..." << std::flush;
  else std::cerr << "fabkit: " << name << " ...\n";
}

void Progress::update(double fraction, const std::string& detail) {
  if (detail != detail_) last_decile_ = -1;  // a new step gets its own line off a terminal
  detail_ = detail;
  update(fraction);
}

void Progress::update(double fraction) {
  if (quiet_) return;
  fraction = std::clamp(fraction, 0.0, 1.0);
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const int pct = static_cast<int>(100.0 * fraction);
  if (tty_) {
    std::cerr << "\r\033[K" << stage_ << (detail_.empty() ? "" : ": " + detail_) << " " << pct << "%";
    if (fraction > 0.02) std::cerr << " ETA " << static_cast<int>(elapsed * (1.0 - fraction) / fraction + 0.5) << "s";
    std::cerr << std::flush;
  } else if (pct / 10 > last_decile_) {
    last_decile_ = pct / 10;
    std::cerr << "fabkit: " << stage_ << (detail_.empty() ? "" : ": " + detail_) << " " << pct << "%\n";
  }
}

void Progress::end_stage() {
  if (quiet_ || stage_.empty()) return;
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2fs", elapsed);
  if (tty_) std::cerr << "\r\033[K" << stage_ << " done (" << buf << ")\n";
  else std::cerr << "fabkit: " << stage_ << " done (" << buf << ")\n";
  stage_.clear();
}

void Progress::abandon_stage() {
  if (!quiet_ && tty_ && !stage_.empty()) std::cerr << "\r\033[K" << std::flush;
  stage_.clear();
}

void Progress::message(const std::string& line) {
  if (quiet_) return;
  std::cerr << (tty_ ? "" : "fabkit: ") << line << "\n";
}

ProgressCallback Progress::callback() {
  return [this](const ProgressEvent& e) {
    switch (e.kind) {
      case ProgressEvent::Kind::kBeginStage: begin_stage(std::string(e.stage)); break;
      case ProgressEvent::Kind::kUpdate: update(e.fraction, std::string(e.text)); break;
      case ProgressEvent::Kind::kUpdateSame: update(e.fraction); break;
      case ProgressEvent::Kind::kEndStage: end_stage(); break;
      case ProgressEvent::Kind::kAbandonStage: abandon_stage(); break;
      case ProgressEvent::Kind::kMessage: message(std::string(e.text)); break;
    }
  };
}

// ---- Report ----
Report::Report(std::string command, int argc, const char* const* argv)
    : start_(std::chrono::steady_clock::now()) {
  json_["fabkit"] = {{"version", fabkit_version()}, {"git_commit", fabkit_git_commit()}, {"blas", blas_description()}};
  json_["command"] = command;
  Json args = Json::array();
  for (int i = 0; i < argc; ++i) args.push_back(argv[i]);
  json_["command_line"] = args;
  json_["input"] = nullptr;
  json_["parameters"] = Json::object();
  json_["stages"] = Json::array();
  json_["results"] = Json::object();
}

void Report::set_input(const std::string& path) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  json_["input"] = {{"path", path}, {"bytes", ec ? 0 : size}, {"sha256", sha256_file(path)}};
}

Report::Stage::Stage(Report& report, std::string name, Progress* progress)
    : report_(report),
      name_(std::move(name)),
      progress_(progress),
      start_(std::chrono::steady_clock::now()),
      exceptions_at_start_(std::uncaught_exceptions()) {
  if (progress_) progress_->begin_stage(name_);
}

Report::Stage::~Stage() {
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  if (std::uncaught_exceptions() > exceptions_at_start_) {
    if (progress_) progress_->abandon_stage();  // unwinding: no "done" line before the error
    return;
  }
  report_.json_["stages"].push_back({{"name", name_}, {"seconds", s}});
  if (progress_) progress_->end_stage();
}

void Report::add_stages(const std::vector<StageTime>& stages) {
  for (const StageTime& s : stages) json_["stages"].push_back({{"name", s.name}, {"seconds", s.seconds}});
}

const Json& Report::finish() {
  json_["total_seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  json_["peak_memory_mib"] = peak_memory_mib();
  return json_;
}

void Report::write(const std::string& path) {
  finish();
  std::ofstream out(path);
  if (!out) throw InputError(path + ": cannot write file (folder missing or not writable)");
  out << json_.dump(2) << "\n";
  if (!out) throw InputError(path + ": write failed");
}

}  // namespace fabkit
