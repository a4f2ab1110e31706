#pragma once
// The two exception types of the core.  The bindings translate them into
// trainbridge.InputError (a ValueError) and trainbridge.SolverError (a RuntimeError).
#include <sstream>
#include <stdexcept>
#include <string>

namespace trainbridge {

// Bad input detected at an API entry: wrong sizes, non-physical values, NaN.
class InputError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// Numerical trouble: a factorisation that fails, a mechanism, NaN in a result.  A failure within a
// time-stepping pass also says at which step (0-based, as the arrays count) and time [s]: the
// bindings put them into the Python error's context (keys "step" and "time").
class SolverError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
  SolverError(const std::string& message, long long step, double time)
      : std::runtime_error(message), step_(step), time_(time) {}
  bool has_step() const noexcept { return step_ >= 0; }
  long long step() const noexcept { return step_; }
  double time() const noexcept { return time_; }

 private:
  long long step_ = -1;  // -1: not within a pass
  double time_ = 0.0;
};

namespace detail {
template <typename... Parts>
std::string concat(const Parts&... parts) {
  std::ostringstream out;
  (out << ... << parts);
  return out.str();
}
}  // namespace detail

}  // namespace trainbridge

// Argument checks at API entry; they say what was expected and what came.
#define TB_CHECK_ARG(condition, ...)                                               \
  do {                                                                             \
    if (!(condition)) throw ::trainbridge::InputError(::trainbridge::detail::concat(__VA_ARGS__)); \
  } while (false)

#define TB_CHECK_SIZE(what, expected, got)                                          \
  TB_CHECK_ARG((expected) == (got), what, ": expected ", (expected), ", got ", (got))
