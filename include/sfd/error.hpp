#pragma once
/// \file error.hpp
/// The one exception type sfd throws for bad user input, and its raise helpers.
///
/// Built without exceptions (-fno-exceptions, e.g. firmware), nothing here
/// throws: a failed check in a throwing API ends in SFD_FATAL(problem), by
/// default a trap. Such code validates with the non-throwing checks instead
/// (`Observer::check`, `Observer::create`, `SandwichPlant::check`, …).

#include "problem.hpp"

#if defined(__cpp_exceptions) || defined(__EXCEPTIONS)
#define SFD_HAS_EXCEPTIONS 1
#else
#define SFD_HAS_EXCEPTIONS 0
#endif

#if SFD_HAS_EXCEPTIONS

#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

namespace sfd {

/// Thrown for invalid input: wrong sizes, non-finite numbers, out-of-range
/// parameters. `field()` names the offending item (e.g. "backlash.m1").
class Error : public std::invalid_argument {
 public:
  Error(std::string field, std::string message)
      : std::invalid_argument(field.empty() ? message : field + ": " + message), field_(std::move(field)),
        message_(std::move(message)) {}
  const std::string& field() const noexcept { return field_; }
  const std::string& message() const noexcept { return message_; }  ///< what() without the field
  /// The same error with its field placed under `scope` ("scope.field").
  Error within(const std::string& scope) const {
    return Error(scope.empty() ? field_ : field_.empty() ? scope : scope + "." + field_, message_);
  }

 private:
  std::string field_, message_;
};

/// "scope.field", or "field" when there is no scope.
inline std::string field_name(const Problem& p) {
  std::string name = p.scope;
  if (!name.empty() && *p.field) name += '.';
  return name + p.field;
}

/// The message of a problem, without its field name.
inline std::string describe(const Problem& p) {
  std::ostringstream os;
  switch (p.kind) {
    case Problem::Kind::None: os << "no problem"; break;
    case Problem::Kind::Shape:
      os << "expected a " << p.rows << "x" << p.cols << " matrix, got " << p.got_rows << "x" << p.got_cols;
      break;
    case Problem::Kind::NotFinite:
      os << "entry (" << p.rows << "," << p.cols << ") is not finite (" << p.value << ")";
      break;
    case Problem::Kind::Range: os << p.rule << ", got " << p.value; break;
    case Problem::Kind::Empty: os << p.rule; break;
  }
  return os.str();
}

namespace detail {

/// The parts written one after another (numbers as an ostream writes them).
template <typename... Parts>
std::string text(const Parts&... parts) {
  std::ostringstream os;
  (os << ... << parts);
  return os.str();
}

/// Cold path: build the message from the parts and throw sfd::Error.
template <typename... Parts>
[[noreturn]] void raise(const std::string& field, const Parts&... parts) {
  throw Error(field, text(parts...));
}


/// Throws the problem as sfd::Error; a Problem of kind None does nothing.
inline void raise_if(const Problem& p) {
  if (p) throw Error(field_name(p), describe(p));
}

}  // namespace detail
}  // namespace sfd

#else  // no exceptions

#ifndef SFD_FATAL
/// What a throwing API does without exceptions when its check fails. Define it
/// before including sfd to report `problem` (an sfd::Problem) your own way.
#define SFD_FATAL(problem) __builtin_trap()
#endif

namespace sfd::detail {

inline void raise_if(const Problem& p) noexcept {
  if (p) SFD_FATAL(p);
}

template <typename Field, typename... Parts>
[[noreturn]] void raise(const Field&, const Parts&...) noexcept {
  SFD_FATAL(Problem::empty("", "sfd check failed"));
  __builtin_unreachable();
}

}  // namespace sfd::detail

#endif
