#include "sfd/design/nonsmooth_bfgs.hpp"

#include <chrono>
#include <cmath>
#include <exception>

#include <Eigen/Dense>

namespace sfd::design {
namespace {

using Vec = Eigen::VectorXd;

/// The objective with the problem's guards: exceptions and NaN become +∞ and are
/// recorded, the budget and the stop flag end the run.
class Guarded {
 public:
  explicit Guarded(const SearchProblem& p) : p_(p), t0_(std::chrono::steady_clock::now()) {}

  /// f(x) and its gradient; false when the run must end (budget, time, stop).
  bool operator()(const Vec& x, double& f, Vec& g) {
    if (p_.stop && p_.stop->load()) return end(DesignStatus::ForcedStop);
    if (evaluations_ >= p_.max_evaluations) return end(DesignStatus::MaxEvaluations);
    if (p_.max_seconds > 0 &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count() > p_.max_seconds)
      return end(DesignStatus::MaxTime);
    ++evaluations_;
    std::vector<double> xs(x.data(), x.data() + x.size()), gs(std::size_t(x.size()), 0.0);
    try {
      f = p_.evaluate_with_gradient(xs, gs);
    } catch (const std::exception& e) {
      f = std::numeric_limits<double>::infinity();
      message_ = std::string("the objective threw: ") + e.what();
    }
    g = Eigen::Map<const Vec>(gs.data(), x.size());
    if (!std::isfinite(f) || !g.allFinite()) f = std::numeric_limits<double>::infinity();
    if (f < best_f_) best_f_ = f, best_x_ = x;
    if (p_.on_evaluation) p_.on_evaluation(evaluations_, best_f_);
    return true;
  }

  bool end(DesignStatus s) {
    status_ = s;
    return false;
  }

  const SearchProblem& p_;
  std::chrono::steady_clock::time_point t0_;
  int evaluations_ = 0;
  double best_f_ = std::numeric_limits<double>::infinity();
  Vec best_x_;
  DesignStatus status_ = DesignStatus::Converged;
  std::string message_;
};

}  // namespace

Outcome minimise_nonsmooth_bfgs(const SearchProblem& problem) {
  if (!problem.evaluate_with_gradient) throw std::invalid_argument("minimise_nonsmooth_bfgs: no gradient");
  Guarded eval(problem);
  Outcome out;
  const Eigen::Index n = Eigen::Index(problem.x0.size());
  Vec x = Eigen::Map<const Vec>(problem.x0.data(), n), g(n);
  double f;
  bool running = eval(x, f, g);
  if (running && !std::isfinite(f)) {
    out.x = problem.x0;
    out.status = DesignStatus::Infeasible;
    out.message = eval.message_.empty() ? "the start is infeasible" : eval.message_;
    out.evaluations = eval.evaluations_;
    return out;
  }
  Eigen::MatrixXd H = Eigen::MatrixXd::Identity(n, n);
  // A first step of about a tenth of the start's size (the gradient's scale is arbitrary).
  if (running && g.norm() > 0) H *= 0.1 * std::max(1.0, x.norm()) / g.norm();
  std::vector<double> history{f};
  bool first = true;
  const double c1 = 1e-4, c2 = 0.9;
  std::string why = "converged";
  while (running) {
    const Vec d = -H * g;
    const double slope = g.dot(d);
    if (!(slope < 0)) {
      why = "no descent direction";
      break;
    }
    // Weak Wolfe: f falls enough (Armijo) and the slope rises enough (curvature);
    // bracket by doubling, then bisect. +∞ counts as "not enough fall".
    double lo = 0, hi = std::numeric_limits<double>::infinity(), t = 1;
    Vec x_new = x, g_new = g;
    double f_new = f;
    bool accepted = false;
    for (int i = 0; i < 50 && running; ++i) {
      x_new = x + t * d;
      running = eval(x_new, f_new, g_new);
      if (!running) break;
      if (!(f_new <= f + c1 * t * slope)) {
        hi = t;
      } else if (!(g_new.dot(d) >= c2 * slope)) {
        lo = t;
      } else {
        accepted = true;
        break;
      }
      t = std::isinf(hi) ? 2 * lo : 0.5 * (lo + hi);
      if (hi - lo < 1e-14 * std::max(1.0, lo)) break;
    }
    if (!accepted) {
      // At a kink the Armijo point may still be lower: keep it if so, then stop.
      if (running && lo > 0) {
        x = x + lo * d;
        running = eval(x, f, g);
      }
      why = "the line search could not progress (a nonsmooth minimum, or roundoff)";
      break;
    }
    const Vec s = x_new - x, y = g_new - g;
    x = x_new, f = f_new, g = g_new;
    const double sy = s.dot(y);
    if (sy > 0) {
      if (first) H *= sy / y.dot(y), first = false;  // scale before the first update
      const double rho = 1 / sy;
      const Vec Hy = H * y;
      H += (rho * rho * y.dot(Hy) + rho) * s * s.transpose() - rho * (Hy * s.transpose() + s * Hy.transpose());
    }
    history.push_back(f);
    if (s.norm() <= problem.xtol_rel * std::max(1.0, x.norm())) {
      why = "the step fell below xtol_rel";
      break;
    }
    if (history.size() > 10 && history[history.size() - 11] - f <= 1e-12 * std::max(1.0, std::abs(f))) {
      why = "f fell by less than 1e-12 over 10 iterations";
      break;
    }
  }
  out.evaluations = eval.evaluations_;
  out.f = eval.best_f_;
  out.feasible = std::isfinite(out.f);
  const Vec& best = eval.best_x_.size() ? eval.best_x_ : x;
  out.x.assign(best.data(), best.data() + best.size());
  out.status = eval.status_;
  out.message = !eval.message_.empty()                 ? eval.message_
                : out.status == DesignStatus::Converged ? why
                                                        : to_string(out.status);
  return out;
}

}  // namespace sfd::design
