#pragma once
/// Error channels (docs/errors.md):
///  - our bug           -> SB_CHECK: always on (also in Release), aborts with file:line.
///  - caller's bad input -> throw std::invalid_argument via sb::InvalidArgument(field, value, expected).
///  - numerical outcomes -> a status enum in the result struct, never an exception.
#include <sstream>
#include <stdexcept>
#include <string>

namespace sb {

[[noreturn]] void CheckFailed(const char* expr, const char* file, int line, const std::string& msg);

/// Throws std::invalid_argument with the message "<field> = <value>: <expected>",
/// e.g. "servo.gain = -0.1: must be > 0".
template <typename T>
[[noreturn]] void InvalidArgument(const std::string& field, const T& value, const std::string& expected) {
  std::ostringstream os;
  os << field << " = " << value << ": " << expected;
  throw std::invalid_argument(os.str());
}

}  // namespace sb

#define SB_CHECK(cond)                                              \
  do {                                                              \
    if (!(cond)) ::sb::CheckFailed(#cond, __FILE__, __LINE__, {});  \
  } while (0)

#define SB_CHECK_MSG(cond, msg)                                         \
  do {                                                                  \
    if (!(cond)) {                                                      \
      std::ostringstream sb_check_os_;                                  \
      sb_check_os_ << msg;                                              \
      ::sb::CheckFailed(#cond, __FILE__, __LINE__, sb_check_os_.str()); \
    }                                                                   \
  } while (0)
