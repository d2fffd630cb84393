#include "core/progress.h"

#include <exception>

namespace fabkit {

StageLog::Scope::Scope(StageLog& log, std::string name)
    : log_(log),
      name_(std::move(name)),
      start_(std::chrono::steady_clock::now()),
      exceptions_at_start_(std::uncaught_exceptions()) {
  log_.current_ = name_;
  log_.emit(ProgressEvent::Kind::kBeginStage, 0.0, {});
}

StageLog::Scope::~Scope() {
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const bool unwinding = std::uncaught_exceptions() > exceptions_at_start_;
  if (!unwinding) log_.times_.push_back({name_, seconds});
  try {
    log_.emit(unwinding ? ProgressEvent::Kind::kAbandonStage : ProgressEvent::Kind::kEndStage, unwinding ? 0.0 : 1.0,
              {});
  } catch (...) {
    if (!unwinding && !log_.pending_) log_.pending_ = std::current_exception();  // a destructor must not throw
  }
  log_.current_.clear();
}

void StageLog::rethrow_pending() const {
  if (!pending_) return;
  const std::exception_ptr e = pending_;
  pending_ = nullptr;
  std::rethrow_exception(e);
}

const std::vector<StageTime>& StageLog::times() const {
  rethrow_pending();
  return times_;
}

void StageLog::emit(ProgressEvent::Kind kind, double fraction, std::string_view text) const {
  rethrow_pending();
  if (!callback_) return;
  ProgressEvent event;
  event.kind = kind;
  event.stage = current_;
  event.fraction = fraction;
  event.text = text;
  callback_(event);
}

void StageLog::update(double fraction, std::string_view detail) const {
  emit(ProgressEvent::Kind::kUpdate, fraction, detail);
}

void StageLog::update(double fraction) const { emit(ProgressEvent::Kind::kUpdateSame, fraction, {}); }

void StageLog::message(std::string_view line) const { emit(ProgressEvent::Kind::kMessage, 0.0, line); }

std::function<void(double)> StageLog::fraction_callback() const {
  if (!callback_) return {};
  return [this](double f) { update(f); };
}

std::function<void(double, const std::string&)> StageLog::detail_callback() const {
  if (!callback_) return {};
  return [this](double f, const std::string& what) { update(f, what); };
}

}  // namespace fabkit
