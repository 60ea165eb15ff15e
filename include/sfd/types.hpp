#pragma once
/// \file types.hpp
/// Matrix aliases and dimension arithmetic shared by every sfd header.
///
/// Sizes are `int` so that `sfd::Dynamic` (= `Eigen::Dynamic`) works wherever a
/// fixed size does: fixed sizes for embedded code, Dynamic for sizes read at
/// run time.

#include <Eigen/Core>

namespace sfd {

inline constexpr int Dynamic = Eigen::Dynamic;
inline constexpr double pi = 3.14159265358979323846;

template <typename Scalar, int Rows, int Cols>
using Matrix = Eigen::Matrix<Scalar, Rows, Cols>;

template <typename Scalar, int N>
using Vector = Eigen::Matrix<Scalar, N, 1>;

template <typename Scalar, int N>
using RowVector = Eigen::Matrix<Scalar, 1, N>;

using MatrixXd = Eigen::MatrixXd;
using VectorXd = Eigen::VectorXd;

namespace detail {
/// a + b, or Dynamic when either is Dynamic.
constexpr int add_dims(int a, int b) { return (a == Dynamic || b == Dynamic) ? Dynamic : a + b; }
}  // namespace detail

}  // namespace sfd
