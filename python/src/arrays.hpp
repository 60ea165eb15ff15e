#pragma once
/// \file arrays.hpp
/// Arrays across the border: the Python layer (sfd/_checks.py) has already
/// turned every input into a finite float64 array of the right rank, so the
/// native functions take C-contiguous views and trust them; outputs are new
/// numpy arrays that own their data.

#include <cstddef>
#include <cstring>
#include <vector>

#include <Eigen/Core>
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>

namespace sfd::python {

namespace nb = nanobind;

/// (channels, samples) float64, read-only, row-major: a signal as numpy holds it.
using SignalView = nb::ndarray<const double, nb::ndim<2>, nb::c_contig, nb::device::cpu>;
/// (samples,) float64, read-only.
using SeriesView = nb::ndarray<const double, nb::ndim<1>, nb::c_contig, nb::device::cpu>;
/// (samples,) bool, read-only.
using MaskView = nb::ndarray<const bool, nb::ndim<1>, nb::c_contig, nb::device::cpu>;

using Array2 = nb::ndarray<nb::numpy, double, nb::ndim<2>>;
using Array1 = nb::ndarray<nb::numpy, double, nb::ndim<1>>;
using BoolArray1 = nb::ndarray<nb::numpy, bool, nb::ndim<1>>;

/// A zero-filled (rows, cols) row-major array whose buffer `data` the caller fills.
inline Array2 new_array(std::size_t rows, std::size_t cols, double*& data) {
  data = new double[rows * cols > 0 ? rows * cols : 1]();
  nb::capsule owner(data, [](void* p) noexcept { delete[] static_cast<double*>(p); });
  return Array2(data, {rows, cols}, owner);
}

/// An Eigen matrix (samples × channels, as the simulation keeps it) as a
/// (channels, samples) array.
inline Array2 channels_by_samples(const Eigen::MatrixXd& m) {
  double* data = nullptr;
  Array2 out = new_array(std::size_t(m.cols()), std::size_t(m.rows()), data);
  // Eigen is column-major: each column of m (one channel) is contiguous already.
  if (m.size() > 0) std::memcpy(data, m.data(), sizeof(double) * std::size_t(m.size()));
  return out;
}

inline Array1 series(const std::vector<double>& v) {
  double* data = new double[v.empty() ? 1 : v.size()];
  if (!v.empty()) std::memcpy(data, v.data(), sizeof(double) * v.size());
  nb::capsule owner(data, [](void* p) noexcept { delete[] static_cast<double*>(p); });
  return Array1(data, {v.size()}, owner);
}

inline BoolArray1 mask(const std::vector<bool>& v) {
  bool* data = new bool[v.empty() ? 1 : v.size()];
  for (std::size_t k = 0; k < v.size(); ++k) data[k] = v[k];
  nb::capsule owner(data, [](void* p) noexcept { delete[] static_cast<bool*>(p); });
  return BoolArray1(data, {v.size()}, owner);
}

inline std::vector<double> to_vector(const SeriesView& v) { return std::vector<double>(v.data(), v.data() + v.shape(0)); }

inline std::vector<bool> to_mask(const MaskView& v) { return std::vector<bool>(v.data(), v.data() + v.shape(0)); }

}  // namespace sfd::python
