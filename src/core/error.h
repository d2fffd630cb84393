// Exception types of the library boundary. The CLI's main() maps them to exit codes:
// InputError -> 2, InfeasibleError -> 3, anything else -> 1 (see README "Exit codes").
#pragma once

#include <stdexcept>
#include <string>

namespace fabkit {

//! Bad input or usage: a file that cannot be read or parsed, an option out of range.
//! The message is one line naming the file (and line/byte where known) and what is wrong.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

//! The input is valid but no result satisfies the requested constraints.
class InfeasibleError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

//! A broken internal invariant (a bug in fabkit, not in the input).
class InternalError : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

}  // namespace fabkit

//! Invariant check that stays on in every build (geometry-central GC_SAFETY_ASSERT style).
#define FABKIT_ASSERT(cond, msg)                                                       \
  do {                                                                                 \
    if (!(cond))                                                                       \
      throw ::fabkit::InternalError(std::string(__FILE__) + ":" +                      \
                                    std::to_string(__LINE__) + ": " #cond ": " + (msg)); \
  } while (false)
