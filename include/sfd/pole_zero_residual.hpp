#pragma once
/// \file pole_zero_residual.hpp
/// For one output the residual is a scalar filter of a signal that does not
/// depend on the gains (docs/method.md §4.4):
///   r = R(q) (y − G(q) u),  R(z) = det(zI − Al) det(zI − K1) / det(zI − Ã),
/// G the nominal model. With a(z) = det(zI − Al) and M(z) = C adj(zI − Al) B,
/// written in the delay q⁻¹ (ã, M̃, k̃1, d̃ of equal degrees, ã, k̃1, d̃ monic):
///   s(k) = ã(q⁻¹) y(k) − M̃(q⁻¹) u(k)      a FIR of the data, once per record,
///   r(k) = k̃1(q⁻¹) / d̃(q⁻¹) s(k)          the zeros of K1 over the poles of Ã.
/// Both from zero state: exactly the observer started at x̂ = 0, z = 0, with
/// no unstable recursion on the data even for an unstable Al. The filter is
/// a cascade of first- and second-order sections — n + 2m multiply-adds a
/// sample for n + m poles, against (n + m)² for the observer's recursion — and
/// it needs the poles only, not the gains that place them: the pole-space
/// searches score a candidate before (and without) solving for its gains.

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <vector>

#include <Eigen/Core>
#include <Eigen/LU>

#include "detail/checks.hpp"
#include "plant.hpp"
#include "stability.hpp"
#include "types.hpp"

namespace sfd {

/// A factor 1 + a1 q⁻¹ + a2 q⁻² of a polynomial in the delay (a2 = 0: first order).
struct Section {
  double a1 = 0, a2 = 0;
};

/// The sections of Π (1 − λ q⁻¹) over conjugate-closed roots λ: each complex
/// pair one section, the real roots two at a time in the order given.
/// Throws sfd::Error for roots that are not conjugate-closed.
inline std::vector<Section> sections_of(const Eigen::VectorXcd& roots) {
  std::vector<Section> out;
  std::vector<double> real;
  std::vector<std::complex<double>> upper, lower;
  for (Eigen::Index i = 0; i < roots.size(); ++i) {
    const auto l = roots(i);
    const double tol = 1e-9 * std::max(1.0, std::abs(l));
    if (std::abs(l.imag()) <= tol) real.push_back(l.real());
    else (l.imag() > 0 ? upper : lower).push_back(l);
  }
  if (upper.size() != lower.size()) detail::raise("roots", "are not closed under conjugation");
  for (const auto& l : upper) {
    const auto match = std::min_element(lower.begin(), lower.end(), [&](auto a, auto b) {
      return std::abs(a - std::conj(l)) < std::abs(b - std::conj(l));
    });
    if (std::abs(*match - std::conj(l)) > 1e-6 * std::max(1.0, std::abs(l)))
      detail::raise("roots", "are not closed under conjugation");
    lower.erase(match);
    out.push_back({-2 * l.real(), std::norm(l)});
  }
  std::size_t i = 0;
  for (; i + 1 < real.size(); i += 2)
    out.push_back({-(real[i] + real[i + 1]), real[i] * real[i + 1]});
  if (i < real.size()) out.push_back({-real[i], 0});
  return out;
}

/// The coefficients 1, c1, …, c_degree of the product of sections (a product
/// of `degree` roots: the coefficients beyond it, from first-order sections, are 0).
inline VectorXd polynomial_of(const std::vector<Section>& sections, Eigen::Index degree) {
  VectorXd c = VectorXd::Ones(1);
  for (const auto& s : sections) {
    VectorXd next = VectorXd::Zero(c.size() + 2);
    next.head(c.size()) += c;
    next.segment(1, c.size()) += s.a1 * c;
    next.segment(2, c.size()) += s.a2 * c;
    c = next;
  }
  if (c.size() < degree + 1) detail::raise("sections", "give a polynomial of degree ", c.size() - 1, ", not ", degree);
  return c.head(degree + 1);
}

/// 1, ã1, …, ãn with det(I − x A) = Σ ãi xⁱ (so det(zI − A) = Σ ãi z^(n−i)),
/// from det(I − x A) at the n + 1 roots of unity (LU) and an inverse DFT: no
/// eigenvalues to pair. On the paper's Al (a double pole at 0.8) it agrees
/// with the product over the eigenvalues to 1.8e-15.
inline VectorXd characteristic_polynomial(const MatrixXd& A) {
  const Eigen::Index n = A.rows(), N = n + 1;
  const MatrixXd I = MatrixXd::Identity(n, n);
  Eigen::VectorXcd values(N);
  for (Eigen::Index j = 0; j < N; ++j) {
    const std::complex<double> x = std::polar(1.0, 2 * pi * double(j) / double(N));
    const Eigen::MatrixXcd M = I.cast<std::complex<double>>() - x * A.cast<std::complex<double>>();
    values(j) = n ? Eigen::PartialPivLU<Eigen::MatrixXcd>(M).determinant() : 1.0;
  }
  VectorXd a(N);
  for (Eigen::Index i = 0; i < N; ++i) {
    std::complex<double> c = 0;
    for (Eigen::Index j = 0; j < N; ++j) c += values(j) * std::polar(1.0, -2 * pi * double(i * j) / double(N));
    a(i) = c.real() / double(N);
  }
  a(0) = 1;  // exactly
  return a;
}

/// s(k) = ã(q⁻¹) y(k) − M̃(q⁻¹) u(k): the nominal model's prediction error
/// multiplied through by its characteristic polynomial, a FIR of the data.
class PredictionError {
 public:
  template <typename Dims>
  explicit PredictionError(const NominalModel<double, Dims>& model) {
    const MatrixXd Al = model.Al, B = model.B, C = model.C;
    if (C.rows() != 1) detail::raise("C", "the pole-zero residual is for one output, C has ", C.rows(), " rows");
    const Eigen::Index n = Al.rows();
    a_ = characteristic_polynomial(Al);
    // M̃_j = Σ_{i<j} ã_i C Al^(j−1−i) B (the Markov series times ã, cut by Cayley–Hamilton).
    std::vector<MatrixXd> markov;
    MatrixXd AkB = B;
    for (Eigen::Index k = 0; k < n; ++k) {
      markov.push_back(C * AkB);
      AkB = Al * AkB;
    }
    M_ = MatrixXd::Zero(n, B.cols());
    for (Eigen::Index j = 1; j <= n; ++j)
      for (Eigen::Index i = 0; i < j; ++i) M_.row(j - 1) += a_(i) * markov[std::size_t(j - 1 - i)];
  }

  /// ã: 1, ã1, …, ãn (the impulse response of s to the output: where the noise enters).
  const VectorXd& output_polynomial() const { return a_; }

  /// s for a record: u is samples × nu, y the samples; s is resized.
  void apply(const MatrixXd& u, const VectorXd& y, VectorXd& s) const {
    const Eigen::Index K = y.size(), n = M_.rows();
    s.resize(K);
    for (Eigen::Index k = 0; k < K; ++k) {
      double v = 0;
      for (Eigen::Index i = 0; i <= n && i <= k; ++i) v += a_(i) * y(k - i);
      for (Eigen::Index j = 1; j <= n && j <= k; ++j) v -= M_.row(j - 1).dot(u.row(k - j));
      s(k) = v;
    }
  }

 private:
  VectorXd a_;
  MatrixXd M_;
};

/// k̃1(q⁻¹) / d̃(q⁻¹) as a cascade of sections, each a zero factor over a
/// pole factor (either may be 1).
struct PoleZeroFilter {
  struct Stage {
    Section zero, pole;
    int zero_from = -1, pole_from = -1;  ///< which factor of pair()'s lists this stage holds (−1: none)
  };
  std::vector<Stage> stages;

  /// Each zero factor goes over the pole factor nearest to it, so that no
  /// stage has a gain the next must cancel: a notch and a slow pole near z = 1
  /// in separate stages cost the paper's example two digits (3e-10 against
  /// 3e-12 of the residual's size). Throws sfd::Error for more zeros than poles or roots that are
  /// not conjugate-closed.
  static PoleZeroFilter of(const Eigen::VectorXcd& zeros, const Eigen::VectorXcd& poles) {
    if (zeros.size() > poles.size()) detail::raise("zeros", "are ", zeros.size(), ", more than the ", poles.size(), " poles");
    return pair(sections_of(zeros), sections_of(poles));
  }

  /// The same from the factors themselves (the search's variables).
  static PoleZeroFilter pair(const std::vector<Section>& zeros, const std::vector<Section>& poles) {
    PoleZeroFilter f;
    std::vector<int> left(poles.size());
    for (std::size_t i = 0; i < poles.size(); ++i) left[i] = int(i);
    for (std::size_t j = 0; j < zeros.size(); ++j) {
      if (left.empty()) {
        f.stages.push_back({zeros[j], Section{}, int(j), -1});
        continue;
      }
      std::size_t best = 0;
      for (std::size_t i = 1; i < left.size(); ++i)
        if (distance(zeros[j], poles[std::size_t(left[i])]) < distance(zeros[j], poles[std::size_t(left[best])])) best = i;
      f.stages.push_back({zeros[j], poles[std::size_t(left[best])], int(j), left[best]});
      left.erase(left.begin() + std::ptrdiff_t(best));
    }
    for (int i : left) f.stages.push_back({Section{}, poles[std::size_t(i)], -1, i});
    return f;
  }

  /// Adds Σ_k λ(k) ∂r(k)/∂c for every coefficient c of every stage to
  /// `zeros[zero_from]` = (∂b1, ∂b2) and `poles[pole_from]` = (∂a1, ∂a2), for
  /// r = this filter applied to s (given, as `r`):
  ///   ∂r/∂a_i = −q⁻ⁱ r / P (the stage's pole factor P),
  ///   ∂r/∂b_i = q⁻ⁱ u, u = s through every factor but the stage's zero factor.
  /// `work` is scratch.
  void add_gradient(const VectorXd& s, const VectorXd& r, const VectorXd& lambda,
                    std::vector<std::array<double, 2>>& zeros, std::vector<std::array<double, 2>>& poles,
                    VectorXd& work) const {
    const Eigen::Index K = r.size();
    auto lagged = [&](const VectorXd& w, double& d1, double& d2) {
      d1 = d2 = 0;
      for (Eigen::Index k = 1; k < K; ++k) d1 += lambda(k) * w(k - 1);
      for (Eigen::Index k = 2; k < K; ++k) d2 += lambda(k) * w(k - 2);
    };
    for (std::size_t i = 0; i < stages.size(); ++i) {
      const Stage& st = stages[i];
      double d1 = 0, d2 = 0;
      if (st.pole_from >= 0) {
        work = r;
        PoleZeroFilter{{{Section{}, st.pole}}}.apply(work);
        lagged(work, d1, d2);
        poles[std::size_t(st.pole_from)][0] -= d1;
        poles[std::size_t(st.pole_from)][1] -= d2;
      }
      if (st.zero_from >= 0) {
        PoleZeroFilter without = *this;
        without.stages[i].zero = Section{};
        work = s;
        without.apply(work);
        lagged(work, d1, d2);
        zeros[std::size_t(st.zero_from)][0] += d1;
        zeros[std::size_t(st.zero_from)][1] += d2;
      }
    }
  }

  /// x ← the filter applied to x, from zero state, in place: sample by sample
  /// through all stages, so that the stages' recursions overlap in the
  /// processor; up to 8 stages at a time with their state in registers.
  void apply(Eigen::Ref<VectorXd> x) const {
    for (std::size_t first = 0; first < stages.size(); first += 8) {
      const Stage* st = stages.data() + first;
      switch (std::min<std::size_t>(8, stages.size() - first)) {
        case 1: run<1>(st, x); break;
        case 2: run<2>(st, x); break;
        case 3: run<3>(st, x); break;
        case 4: run<4>(st, x); break;
        case 5: run<5>(st, x); break;
        case 6: run<6>(st, x); break;
        case 7: run<7>(st, x); break;
        default: run<8>(st, x); break;
      }
    }
  }

 private:
  template <int S>
  static void run(const Stage* st, Eigen::Ref<VectorXd> x) {
    double x1[S] = {}, x2[S] = {}, r1[S] = {}, r2[S] = {};  // per stage: its last inputs and outputs
    for (Eigen::Index k = 0; k < x.size(); ++k) {
      double in = x(k);
      for (int i = 0; i < S; ++i) {
        const Section &z = st[i].zero, &p = st[i].pole;
        const double r = in + z.a1 * x1[i] + z.a2 * x2[i] - p.a2 * r2[i] - p.a1 * r1[i];
        x2[i] = x1[i];
        x1[i] = in;
        r2[i] = r1[i];
        r1[i] = r;
        in = r;
      }
      x(k) = in;
    }
  }

  /// How far apart two factors' roots lie (the larger root of each, compared).
  static double distance(const Section& a, const Section& b) {
    auto root = [](const Section& s) {
      if (s.a2 == 0) return std::complex<double>(-s.a1);
      const std::complex<double> disc = std::sqrt(std::complex<double>(s.a1 * s.a1 - 4 * s.a2));
      return (-s.a1 + disc) / 2.0;
    };
    return std::abs(root(a) - root(b));
  }
};

}  // namespace sfd
