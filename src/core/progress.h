// How a library pipeline tells its caller how far it has got, and how long each of its stages
// took. A pipeline takes a ProgressCallback (the CLI's draws the terminal bar of core/report.h,
// the Python bindings' calls a Python function) and returns the StageTime list in its result.
#pragma once

#include <chrono>
#include <exception>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

namespace fabkit {

//! One thing a pipeline says about its progress, always from the thread that called it.
struct ProgressEvent {
  enum class Kind {
    kBeginStage,    //!< `stage` starts
    kUpdate,        //!< `fraction` of `stage` done; `text` says what it is doing now
    kUpdateSame,    //!< `fraction` of `stage` done, still doing what the last kUpdate said
    kEndStage,      //!< `stage` ended normally
    kAbandonStage,  //!< `stage` ended by an exception (the error says why)
    kMessage,       //!< a plain informational line in `text`
  };
  Kind kind = Kind::kMessage;
  std::string_view stage;  //!< the current stage ("" outside any)
  double fraction = 0.0;   //!< in [0, 1] for the updates
  std::string_view text;
};

using ProgressCallback = std::function<void(const ProgressEvent&)>;

//! Wall seconds since `start` (steady clock).
inline double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

//! Wall time of one stage of a pipeline, in the order the stages ran.
struct StageTime {
  std::string name;
  double seconds = 0.0;
};

//! The stage log a pipeline keeps while it runs: times its stages (times()) and forwards every
//! event to the caller's callback (none: silent). Stages do not nest. The callback may throw (the
//! Python bindings' does for Ctrl-C): from an update or message the exception propagates at once;
//! from a stage's end, which runs in a destructor, it is kept and thrown by the next event or by
//! times(), so it still ends the pipeline.
class StageLog {
 public:
  explicit StageLog(ProgressCallback callback = {}) : callback_(std::move(callback)) {}

  //! RAII: the stage begins now and ends when this goes out of scope; it is timed only if it
  //! ends normally (an exception unwinding through it abandons it).
  class Scope {
   public:
    Scope(StageLog& log, std::string name);
    ~Scope();
    Scope(const Scope&) = delete;
    Scope& operator=(const Scope&) = delete;

   private:
    StageLog& log_;
    std::string name_;
    std::chrono::steady_clock::time_point start_;
    int exceptions_at_start_;
  };
  [[nodiscard]] Scope stage(std::string name) { return Scope(*this, std::move(name)); }

  void update(double fraction, std::string_view detail) const;  //!< fraction of the current stage
  void update(double fraction) const;                            //!< the same, same detail as before
  void message(std::string_view line) const;

  //! A callback for a sub-algorithm's `double fraction` progress option (same detail as before).
  std::function<void(double)> fraction_callback() const;
  //! A callback for a sub-algorithm's (fraction, what) progress option.
  std::function<void(double, const std::string&)> detail_callback() const;

  //! The stages timed so far (throws what a stage's end kept, see above).
  const std::vector<StageTime>& times() const;

 private:
  void emit(ProgressEvent::Kind kind, double fraction, std::string_view text) const;
  void rethrow_pending() const;

  ProgressCallback callback_;
  mutable std::exception_ptr pending_;  // thrown by the callback at a stage's end
  std::string current_;
  std::vector<StageTime> times_;
};

}  // namespace fabkit
