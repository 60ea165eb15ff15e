#pragma once
/// \file error.hpp
/// The one exception type sfd throws for bad user input, and its raise helper.

#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

namespace sfd {

/// Thrown for invalid input: wrong sizes, non-finite numbers, out-of-range
/// parameters. `field()` names the offending item (e.g. "backlash.m1").
class Error : public std::invalid_argument {
 public:
  Error(std::string field, const std::string& message)
      : std::invalid_argument(field.empty() ? message : field + ": " + message), field_(std::move(field)) {}
  const std::string& field() const noexcept { return field_; }

 private:
  std::string field_;
};

namespace detail {

/// Cold path: build the message from the parts and throw sfd::Error.
template <typename... Parts>
[[noreturn]] void raise(const std::string& field, const Parts&... parts) {
  std::ostringstream os;
  (os << ... << parts);
  throw Error(field, os.str());
}

}  // namespace detail
}  // namespace sfd
