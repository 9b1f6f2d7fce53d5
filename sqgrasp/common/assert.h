#pragma once

// The three tiers of errors (STYLE.md rule 9, after Drake):
//  - SQGRASP_ASSERT(condition, message): a debug-only check of an invariant
//    that is too costly to test in release builds (compiled out under NDEBUG;
//    the condition is then not evaluated).
//  - SQGRASP_DEMAND(condition, message): an always-on check of an invariant.
//  - Bad user input throws std::invalid_argument from the function that
//    received it, naming the input, the value and a fix (see option_checks.h).
// A failed invariant is a bug of sqgrasp, not of the caller: it throws
// sqgrasp::InternalError (never aborts, so a CLI reports it with exit code 1
// and Python sees an exception). The message is a stream expression, so it
// can carry the offending values:
//   SQGRASP_DEMAND(q.size() == dof, "solver returned " << q.size() << " joints, not " << dof);

#include <sstream>
#include <stdexcept>
#include <string>

namespace sqgrasp {

/// A violated invariant: a bug of sqgrasp (or of a callback it was given),
/// never bad input. what() names the function, the file and line, the
/// condition and the values the check reported.
class InternalError : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

namespace internal {

/// Throws InternalError "<function>(): invariant '<condition>' failed at
/// <file>:<line>: <details>".
[[noreturn]] void ThrowInvariantFailure(const char* condition, const char* function,
                                        const char* file, int line, const std::string& details);

}  // namespace internal
}  // namespace sqgrasp

#define SQGRASP_DEMAND(condition, message)                                                 \
  do {                                                                                     \
    if (!(condition)) {                                                                    \
      std::ostringstream sqgrasp_demand_details_;                                          \
      sqgrasp_demand_details_ << message;                                                  \
      ::sqgrasp::internal::ThrowInvariantFailure(#condition, __func__, __FILE__, __LINE__, \
                                                 sqgrasp_demand_details_.str());           \
    }                                                                                      \
  } while (false)

#ifdef NDEBUG
// Compiled, so that it cannot rot, but never evaluated.
#define SQGRASP_ASSERT(condition, message)         \
  do {                                             \
    if (false) SQGRASP_DEMAND(condition, message); \
  } while (false)
#else
#define SQGRASP_ASSERT(condition, message) SQGRASP_DEMAND(condition, message)
#endif
