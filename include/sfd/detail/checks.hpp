#pragma once
/// \file detail/checks.hpp
/// Input checks shared by the model headers; each throws sfd::Error naming the field.

#include <cmath>
#include <string>

#include <Eigen/Core>

#include "../error.hpp"

namespace sfd::detail {

template <typename Derived>
void check_shape(const std::string& field, const Eigen::MatrixBase<Derived>& M, Eigen::Index rows,
                 Eigen::Index cols) {
  if (M.rows() != rows || M.cols() != cols)
    raise(field, "expected a ", rows, "x", cols, " matrix, got ", M.rows(), "x", M.cols());
}

template <typename Derived>
void check_finite(const std::string& field, const Eigen::MatrixBase<Derived>& M) {
  for (Eigen::Index j = 0; j < M.cols(); ++j)
    for (Eigen::Index i = 0; i < M.rows(); ++i)
      if (!std::isfinite(static_cast<double>(M(i, j))))
        raise(field, "entry (", i, ",", j, ") is not finite (", static_cast<double>(M(i, j)), ")");
}

template <typename Derived>
void check_matrix(const std::string& field, const Eigen::MatrixBase<Derived>& M, Eigen::Index rows,
                  Eigen::Index cols) {
  check_shape(field, M, rows, cols);
  check_finite(field, M);
}

template <typename Scalar>
void check_finite_scalar(const std::string& field, Scalar value) {
  if (!std::isfinite(static_cast<double>(value))) raise(field, "must be finite, got ", static_cast<double>(value));
}

}  // namespace sfd::detail
