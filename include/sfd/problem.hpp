#pragma once
/// \file problem.hpp
/// What a non-throwing check reports: nothing, or the first bad item. Plain data
/// with static strings only, so code built without exceptions or a heap (firmware)
/// can validate its inputs and decide what to do; the throwing APIs turn the same
/// Problem into an sfd::Error with a full message.

#include <Eigen/Core>

namespace sfd {

struct Problem {
  enum class Kind {
    None,       ///< no problem: the check passed
    Shape,      ///< wrong size: expected rows×cols, got got_rows×got_cols
    NotFinite,  ///< entry (rows, cols) is NaN or infinite: value
    Range,      ///< value breaks `rule` (e.g. "must be > 0")
    Empty,      ///< a size that must be ≥ 1 is 0: `rule` says which
  };
  Kind kind = Kind::None;
  const char* scope = "";  ///< prefix of the field, e.g. "backlash"; may be empty
  const char* field = "";  ///< e.g. "m1", "K2"
  const char* rule = "";   ///< Range, Empty: what must hold
  Eigen::Index rows = 0, cols = 0;
  Eigen::Index got_rows = 0, got_cols = 0;
  double value = 0;

  /// True when there is a problem (so `if (auto p = check(...))` reads naturally).
  constexpr explicit operator bool() const noexcept { return kind != Kind::None; }

  static constexpr Problem shape(const char* field, Eigen::Index rows, Eigen::Index cols, Eigen::Index got_rows,
                                 Eigen::Index got_cols) noexcept {
    Problem p;
    p.kind = Kind::Shape;
    p.field = field;
    p.rows = rows;
    p.cols = cols;
    p.got_rows = got_rows;
    p.got_cols = got_cols;
    return p;
  }
  static constexpr Problem not_finite(const char* field, Eigen::Index i, Eigen::Index j, double value) noexcept {
    Problem p;
    p.kind = Kind::NotFinite;
    p.field = field;
    p.rows = i;
    p.cols = j;
    p.value = value;
    return p;
  }
  static constexpr Problem range(const char* field, const char* rule, double value) noexcept {
    Problem p;
    p.kind = Kind::Range;
    p.field = field;
    p.rule = rule;
    p.value = value;
    return p;
  }
  static constexpr Problem empty(const char* field, const char* rule) noexcept {
    Problem p;
    p.kind = Kind::Empty;
    p.field = field;
    p.rule = rule;
    return p;
  }
  /// The same problem with its field placed under `prefix` (one level deep).
  constexpr Problem within(const char* prefix) const noexcept {
    Problem p = *this;
    p.scope = prefix;
    return p;
  }
};

}  // namespace sfd
