#pragma once
/// \file detail/checks.hpp
/// Input checks shared by the model headers. The `*_problem` forms never throw
/// and return the first Problem found (usable without exceptions); the `check_*`
/// forms throw it as sfd::Error naming the field.

#include <cmath>

#include <Eigen/Core>

#include "../error.hpp"
#include "../problem.hpp"

namespace sfd::detail {

template <typename Derived>
Problem shape_problem(const char* field, const Eigen::MatrixBase<Derived>& M, Eigen::Index rows,
                      Eigen::Index cols) noexcept {
  if (M.rows() != rows || M.cols() != cols) return Problem::shape(field, rows, cols, M.rows(), M.cols());
  return {};
}

template <typename Derived>
Problem finite_problem(const char* field, const Eigen::MatrixBase<Derived>& M) noexcept {
  for (Eigen::Index j = 0; j < M.cols(); ++j)
    for (Eigen::Index i = 0; i < M.rows(); ++i)
      if (!std::isfinite(M(i, j))) return Problem::not_finite(field, i, j, static_cast<double>(M(i, j)));
  return {};
}

template <typename Derived>
Problem matrix_problem(const char* field, const Eigen::MatrixBase<Derived>& M, Eigen::Index rows,
                       Eigen::Index cols) noexcept {
  if (Problem p = shape_problem(field, M, rows, cols)) return p;
  return finite_problem(field, M);
}

template <typename Scalar>
Problem scalar_problem(const char* field, Scalar value) noexcept {
  if (!std::isfinite(value)) return Problem::range(field, "must be finite", static_cast<double>(value));
  return {};
}

#if SFD_HAS_EXCEPTIONS

template <typename Derived>
void check_shape(const std::string& field, const Eigen::MatrixBase<Derived>& M, Eigen::Index rows,
                 Eigen::Index cols) {
  raise_if(shape_problem(field.c_str(), M, rows, cols));
}

template <typename Derived>
void check_finite(const std::string& field, const Eigen::MatrixBase<Derived>& M) {
  raise_if(finite_problem(field.c_str(), M));
}

template <typename Derived>
void check_matrix(const std::string& field, const Eigen::MatrixBase<Derived>& M, Eigen::Index rows,
                  Eigen::Index cols) {
  raise_if(matrix_problem(field.c_str(), M, rows, cols));
}

template <typename Scalar>
void check_finite_scalar(const std::string& field, Scalar value) {
  raise_if(scalar_problem(field.c_str(), value));
}

#endif

}  // namespace sfd::detail
