// The host side of the firmware test.
//   firmware_reference samples NONLINEARITY CONFIG COUNT OUT.hpp
//       writes the embedded data: the configuration's plant (of the paper's sizes) with
//       the named nonlinearity ("configured", its own backlash, or "prandtl_ishlinskii",
//       a three-play hysteresis of fixed size), and COUNT samples (at most the
//       configuration's) of its signals and first scenario's faults, u, d, f and y,
//       all rounded to float.
//   firmware_reference check NONLINEARITY CONFIG COUNT OBSERVER QEMU_OUTPUT [NM_OUTPUT TRACE]
//       recomputes the same samples, runs the observer in double precision on the
//       same float inputs and float-rounded gains, and compares with what the
//       firmware printed: each residual must lie within an a-priori bound on the
//       float rounding (below) — or, for a model with a free direction, where the
//       firmware re-centres, within 1e-3 of the threshold; the float plant must take
//       the same branches.
//       With `arm-none-eabi-nm -S` output and a QEMU instruction trace (-singlestep
//       -d exec) it also reports code sizes and instructions per sample, and fails
//       if a heap or exception symbol was linked.
//
// The bound. In float, each row of a matrix-vector sum of t products has error
// at most γ_t·Σ|a_i b_i| (γ_t = t u/(1 − t u), u = 2⁻²⁴; Higham, Accuracy and
// Stability, §3.1), whatever the summation order or FMA use. Per sample that is
// a local error w(k) in (x̂, z) and δr(k) in r. The errors then evolve as
// e(k+1) = Φ e(k) + w(k) + [K4; K2] δr(k), Φ = [Al − K4 C, K3; −K2 C, K1]
// (Ã up to the sign of z), and r_float − r_double = −[C 0] e(k) + δr(k), so
//   |Δr(k)| ≤ Σ_{j<k} ‖[C 0] Φ^{k−1−j}‖∞ (‖w(j)‖∞ + ‖[K4; K2]‖∞ |δr(j)|) + |δr(k)|,
// evaluated on the double trajectory (first order: O(u²) terms are dropped, so
// the bound is given a factor of 1.01).

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "sfd/any_nonlinearity.hpp"
#include "sfd/free_directions.hpp"
#include "sfd/noise.hpp"
#include "sfd/observer.hpp"
#include "sfd/paper_example.hpp"
#include "sfd/plant_simulator.hpp"
#include "sfd_app/config.hpp"
#include "sfd_app/embedded_header.hpp"
#include "sfd_app/simulation.hpp"

namespace {

int count = 0;  // samples: the COUNT argument, at most the configuration's
using Dims = sfd::paper::Dims;
using Plant = sfd::SandwichPlant<double, Dims, sfd::AnyNonlinearity<double>>;
using Mat = Eigen::MatrixXd;
constexpr int hysteresis_plays = 3;

double to_float(double x) { return static_cast<double>(static_cast<float>(x)); }
template <typename M>
M to_float(M m) {
  return m.unaryExpr([](double x) { return to_float(x); });
}

/// The configuration's plant (of the paper's sizes) with the named nonlinearity
/// ("configured": its own backlash; "prandtl_ishlinskii": a three-play hysteresis of
/// fixed size), every parameter rounded to float.
Plant float_plant(const sfd::app::Config& config, const std::string& nonlinearity) {
  const auto& c = config.plant;
  if (c.A11.rows() != Dims::N1 || c.A22.rows() != Dims::N2 || c.B11.cols() != Dims::NU || c.C2.rows() != Dims::P ||
      c.E.cols() != Dims::Q || c.Bf.cols() != Dims::NF)
    throw std::runtime_error("the firmware test needs the paper's sizes (n1 = n2 = 2, nu = p = 1, q = 3, nf = 2)");
  Plant p;
  p.A11 = to_float(Mat(c.A11));
  p.B11 = to_float(Mat(c.B11));
  p.C1 = to_float(Mat(c.C1));
  p.A22 = to_float(Mat(c.A22));
  p.B22 = to_float(Mat(c.B22));
  p.C2 = to_float(Mat(c.C2));
  p.mu_l = to_float(c.mu_l);
  p.dA = to_float(Mat(c.dA));
  p.dB = to_float(Mat(c.dB));
  p.E = to_float(Mat(c.E));
  p.Dd = to_float(Mat(c.Dd));
  p.Bf = to_float(Mat(c.Bf));
  p.Df = to_float(Mat(c.Df));
  if (nonlinearity == "configured") {
    const auto* b = c.nonlinearity.get_if<sfd::BacklashParams<double>>();
    if (!b) throw std::runtime_error("the configured nonlinearity must be a backlash");
    p.nonlinearity = sfd::BacklashParams<double>{to_float(b->m1), to_float(b->m2), to_float(b->D1), to_float(b->D2),
                                                 to_float(b->v0)};
  } else if (nonlinearity == "prandtl_ishlinskii") {
    // Plays of three widths around the paper's gap, weights summing to its slope 0.8.
    sfd::PrandtlIshlinskiiParams<double> h;
    h.p0 = to_float(0.1);
    h.radii = to_float(Eigen::Vector3d(0.02, 0.05, 0.1));
    h.weights = to_float(Eigen::Vector3d(0.3, 0.25, 0.15));
    h.initial = Eigen::Vector3d::Zero();
    static_assert(hysteresis_plays == 3);
    p.nonlinearity = h;
  } else {
    throw std::runtime_error("unknown nonlinearity " + nonlinearity + " (configured, prandtl_ishlinskii)");
  }
  return p;
}

struct Samples {
  std::vector<double> u, d, f, y;  // row k: nu, q, nf, p values
  std::vector<int> branch;         // the double plant's nonlinearity branch
};

/// The configuration's signals and its first scenario's faults, rounded to float,
/// through the float-rounded plant in double precision.
Samples make_samples(const sfd::app::Config& config, const Plant& plant) {
  std::vector<std::vector<double>> u, d;
  for (const auto& s : config.inputs) u.push_back(sfd::app::signal_samples(s.signal, count, config.sample_time, 1));
  for (std::size_t j = 0; j < config.disturbances.size(); ++j)
    d.push_back(sfd::app::signal_samples(config.disturbances[j].signal, count, config.sample_time, 1 + j));
  const auto& faults = config.scenarios.at(0).faults;
  Samples s;
  sfd::PlantSimulator<double, Dims, sfd::AnyNonlinearity<double>> sim(plant);
  auto out = sim.make_step();
  for (int k = 0; k < count; ++k) {
    const Eigen::Matrix<double, 1, 1> uk{to_float(u[0][k])};
    const Eigen::Vector3d dk{to_float(d[0][k]), to_float(d[1][k]), to_float(d[2][k])};
    const Eigen::Vector2d fk{to_float(sfd::app::fault_value(faults[0], k)), to_float(sfd::app::fault_value(faults[1], k))};
    sim.step(uk, dk, fk, out);
    s.u.push_back(uk(0));
    s.d.insert(s.d.end(), dk.data(), dk.data() + 3);
    s.f.insert(s.f.end(), fk.data(), fk.data() + 2);
    s.y.push_back(out.y(0));
    s.branch.push_back(out.branch);
  }
  return s;
}

void write_array(std::ostream& os, const char* name, const std::vector<double>& v) {
  os << "inline constexpr std::array<float, " << v.size() << "> " << name << " = {";
  for (std::size_t i = 0; i < v.size(); ++i) os << (i % 8 ? " " : "\n    ") << sfd::app::cpp_literal(v[i], true) << ",";
  os << "\n};\n";
}
template <typename M>
void write_matrix(std::ostream& os, const char* name, const M& m) {
  std::vector<double> v;
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    for (Eigen::Index j = 0; j < m.cols(); ++j) v.push_back(m(i, j));
  write_array(os, name, v);
}

/// The nonlinearity as the firmware declares it: its type and a function giving its parameters.
void write_nonlinearity(std::ostream& os, const Plant& p) {
  const auto f = [](double x) { return sfd::app::cpp_literal(x, true); };
  if (const auto* b = p.nonlinearity.get_if<sfd::BacklashParams<double>>()) {
    os << "using Nonlinearity = sfd::Backlash<float>;\n"
       << "inline Nonlinearity::Params nonlinearity() { return {" << f(b->m1) << ", " << f(b->m2) << ", " << f(b->D1)
       << ", " << f(b->D2) << ", " << f(b->v0) << "}; }\n";
  } else if (const auto* h = p.nonlinearity.get_if<sfd::PrandtlIshlinskiiParams<double>>()) {
    const auto list = [&](const Eigen::VectorXd& v) {
      std::string s;
      for (Eigen::Index i = 0; i < v.size(); ++i) s += (i ? ", " : "") + f(v(i));
      return s;
    };
    os << "using Nonlinearity = sfd::PrandtlIshlinskii<float, " << h->plays() << ">;\n"
       << "inline Nonlinearity::Params nonlinearity() {\n  Nonlinearity::Params h;\n  h.p0 = " << f(h->p0)
       << ";\n  h.radii << " << list(h->radii) << ";\n  h.weights << " << list(h->weights)
       << ";\n  h.initial << " << list(h->initial) << ";\n  return h;\n}\n";
  } else {
    throw std::runtime_error("no firmware declaration for this nonlinearity");
  }
}

int write_samples(const std::string& nonlinearity, const char* config_path, const char* path) {
  const auto config = sfd::app::load_config(config_path);
  const Plant p = float_plant(config, nonlinearity);
  const Samples s = make_samples(config, p);
  std::ostringstream os;
  os << "// Generated by firmware_reference (tests/firmware): the plant of " << config_path << "\n"
        "// (" << nonlinearity << " nonlinearity) and " << count << " samples of its first scenario, rounded to float.\n"
        "#pragma once\n\n#include <array>\n\n#include <sfd/backlash.hpp>\n#include <sfd/prandtl_ishlinskii.hpp>\n\n"
        "namespace firmware_samples {\n\n"
     << "inline constexpr int count = " << count << ";\n"
     << "inline constexpr int n1 = 2, n2 = 2, nu = 1, p = 1, q = 3, nf = 2;\n";
  write_matrix(os, "A11", p.A11);
  write_matrix(os, "B11", p.B11);
  write_matrix(os, "C1", p.C1);
  write_matrix(os, "A22", p.A22);
  write_matrix(os, "B22", p.B22);
  write_matrix(os, "C2", p.C2);
  write_nonlinearity(os, p);
  os << "inline constexpr float mu_l = " << sfd::app::cpp_literal(p.mu_l, true) << ";\n";
  write_matrix(os, "dA", p.dA);
  write_matrix(os, "dB", p.dB);
  write_matrix(os, "E", p.E);
  write_matrix(os, "Dd", p.Dd);
  write_matrix(os, "Bf", p.Bf);
  write_matrix(os, "Df", p.Df);
  write_array(os, "u", s.u);
  write_array(os, "d", s.d);
  write_array(os, "f", s.f);
  write_array(os, "y", s.y);
  os << "\n}  // namespace firmware_samples\n";
  std::ofstream(path) << os.str();
  std::printf("%s: %d samples\n", path, count);
  return 0;
}

struct FirmwareRun {
  std::vector<double> r, y;
  std::vector<int> branch;
  bool done = false;
};

double from_bits(const std::string& hex) {
  const std::uint32_t bits = static_cast<std::uint32_t>(std::stoul(hex, nullptr, 16));
  float f;
  std::memcpy(&f, &bits, sizeof f);
  return f;
}

FirmwareRun read_firmware(const char* path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(std::string("cannot read ") + path);
  FirmwareRun run;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string tag, hex;
    int k = -1, branch = 0;
    ls >> tag;
    if (tag == "done") run.done = true;
    if (tag != "r" && tag != "y") continue;
    ls >> k >> hex;
    auto& v = tag == "r" ? run.r : run.y;
    if (k != int(v.size())) throw std::runtime_error("firmware output out of order at: " + line);
    v.push_back(from_bits(hex));
    if (tag == "y") {
      ls >> branch;
      run.branch.push_back(branch);
    }
  }
  return run;
}

/// The plain observer (the model has no free direction): every residual within the
/// a-priori rounding bound of the file's head comment.
int check_plain(sfd::DynamicObserver<>& obs, const sfd::DynamicGains& g, const Mat& Al, const Mat& B, const Mat& C,
                const Samples& s, const FirmwareRun& fw) {
  const Eigen::Index n = Al.rows(), m = g.m(), p = C.rows(), nu = B.cols();
  // Φ, the error propagation of the observer's own state, and the local bounds.
  Mat Phi(n + m, n + m);
  Phi << Al - g.K4 * C, g.K3, -g.K2 * C, g.K1;
  Mat Kr(n + m, p);
  Kr << g.K4, g.K2;
  Mat Ce = Mat::Zero(p, n + m);
  Ce.leftCols(n) = C;
  const double u_round = std::ldexp(1.0, -24);
  auto gamma = [&](double t) { return t * u_round / (1 - t * u_round); };
  std::vector<double> h(count);  // ‖[C 0] Φ^i‖∞
  Mat CPhi = Ce;
  for (int i = 0; i < count; ++i, CPhi = CPhi * Phi) h[i] = CPhi.cwiseAbs().rowwise().sum().maxCoeff();
  const double kr_norm = Kr.cwiseAbs().rowwise().sum().maxCoeff();

  std::vector<double> local(count), dr(count);
  double max_err = 0, max_ratio = 0, max_r = 0, bound_at_max = 0;
  for (int k = 0; k < count; ++k) {
    Eigen::VectorXd u = Eigen::Map<const Eigen::VectorXd>(&s.u[k * nu], nu);
    Eigen::VectorXd y = Eigen::Map<const Eigen::VectorXd>(&s.y[k * p], p);
    const Eigen::VectorXd xh = obs.state_estimate(), z = obs.internal_state();
    const Eigen::VectorXd r = obs.step(u, y);
    const Eigen::VectorXd br = gamma(double(n + 1)) * (y.cwiseAbs() + C.cwiseAbs() * xh.cwiseAbs());
    const Eigen::VectorXd bx = gamma(double(n + nu + m + p)) * (Al.cwiseAbs() * xh.cwiseAbs() + B.cwiseAbs() * u.cwiseAbs() +
                                                                g.K3.cwiseAbs() * z.cwiseAbs() + g.K4.cwiseAbs() * r.cwiseAbs());
    const Eigen::VectorXd bz = gamma(double(m + p)) * (g.K1.cwiseAbs() * z.cwiseAbs() + g.K2.cwiseAbs() * r.cwiseAbs());
    dr[k] = br.maxCoeff();
    local[k] = std::max(bx.maxCoeff(), m ? bz.maxCoeff() : 0.0) + kr_norm * dr[k];
    double bound = dr[k];
    for (int j = 0; j < k; ++j) bound += h[k - 1 - j] * local[j];
    bound *= 1.01;
    for (Eigen::Index i = 0; i < p; ++i) {
      const double err = std::abs(fw.r[k * p + i] - r(i));
      max_r = std::max(max_r, std::abs(r(i)));
      if (err > max_err) {
        max_err = err;
        bound_at_max = bound;
      }
      max_ratio = std::max(max_ratio, err / bound);
      if (err > bound) {
        std::printf("FAIL: residual %d differs by %.3g, above the rounding bound %.3g\n", k, err, bound);
        return 1;
      }
    }
  }
  std::printf("observer: %d samples, max |r_float - r_double| = %.3g (%.2g of max |r| = %.3g), "
              "rounding bound there %.3g, worst error/bound %.3f\n",
              count, max_err, max_err / max_r, max_r, bound_at_max, max_ratio);

  return 0;
}

/// A model with free directions: the firmware re-centred (sfd::RecentredObserver), so the
/// a-priori bound of the plain form does not describe it. What must hold is the target:
/// every residual within 1e-3 of the threshold of double precision, while |y| runs to
/// hundreds of thresholds; and the plain float form, run here on the host, must miss it
/// (else this case would not show what re-centring is for).
int check_recentred(const sfd::app::Config& config, std::size_t index, sfd::DynamicObserver<>& obs,
                    const sfd::FreeDirections& free, const Samples& s, const FirmwareRun& fw) {
  const double r_t = sfd::app::observer_thresholds(config, config.scenarios.at(0), config.noise_seed).at(index);
  const auto& g = config.observers[index].gains;
  const auto model = sfd::nominal_model(config.plant);
  const auto f = [](const Mat& M) { return Eigen::MatrixXf(M.cast<float>()); };
  sfd::DynamicObserver<float> plain(f(model.Al), f(model.B), f(model.C),
                                    sfd::ObserverGains<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::Dynamic>{
                                        f(g.K1), f(g.K2), f(g.K3), f(g.K4)});
  const Eigen::Index p = model.C.rows(), nu = model.B.cols();
  double max_err = 0, max_plain = 0, max_y = 0;
  for (int k = 0; k < count; ++k) {
    const Eigen::VectorXd u = Eigen::Map<const Eigen::VectorXd>(&s.u[k * nu], nu);
    const Eigen::VectorXd y = Eigen::Map<const Eigen::VectorXd>(&s.y[k * p], p);
    const Eigen::VectorXd r = obs.step(u, y);
    const Eigen::VectorXd rp = plain.step(u.cast<float>(), y.cast<float>()).cast<double>();
    max_y = std::max(max_y, y.cwiseAbs().maxCoeff());
    max_plain = std::max(max_plain, (rp - r).cwiseAbs().maxCoeff());
    for (Eigen::Index i = 0; i < p; ++i) {
      const double err = std::abs(fw.r[k * p + i] - r(i));
      max_err = std::max(max_err, err);
      if (err > 1e-3 * r_t) {
        std::printf("FAIL: residual %d differs by %.3g, above 1e-3 of the threshold %.4g\n", k, err, r_t);
        return 1;
      }
    }
  }
  std::printf("observer (re-centred along %lld free direction(s)): %d samples, |y| up to %.4g = %.0f thresholds, "
              "max |r_float - r_double| = %.3g = %.2g of the threshold %.4g; the plain float form on the host %.3g = "
              "%.2g of it\n",
              static_cast<long long>(free.count()), count, max_y, max_y / r_t, max_err, max_err / r_t, r_t, max_plain,
              max_plain / r_t);
  if (max_plain <= 1e-3 * r_t) {
    std::printf("FAIL: the plain float form meets the target too: this case does not exercise the drift\n");
    return 1;
  }
  return 0;
}

/// The float plant against the double one.
int check_plant(const std::string& nonlinearity, const Samples& s, const FirmwareRun& fw) {
  double max_y_err = 0, max_y = 0;
  int branch_mismatch = 0;
  for (int k = 0; k < count; ++k) {
    max_y_err = std::max(max_y_err, std::abs(fw.y[k] - s.y[k]));
    max_y = std::max(max_y, std::abs(s.y[k]));
    branch_mismatch += fw.branch[k] != s.branch[k];
  }
  std::printf("plant (%s): max |y_float - y_double| = %.3g (%.2g of max |y| = %.3g), branch differs at %d of %d samples\n",
              nonlinearity.c_str(), max_y_err, max_y_err / max_y, max_y, branch_mismatch, count);
  // The plant is nonlinear (the branch switches), so there is no a-priori bound as
  // above; what must hold is that float takes the same branches and stays close.
  if (branch_mismatch > 0 || max_y_err > 1e-4 * max_y) {
    std::printf("FAIL: the float plant departs from the double plant\n");
    return 1;
  }
  return 0;
}

int check(const std::string& nonlinearity, const char* config_path, const std::string& name, const char* output) {
  const auto config = sfd::app::load_config(config_path);
  const sfd::app::ObserverSpec* spec = nullptr;
  std::size_t index = 0;
  for (std::size_t i = 0; i < config.observers.size(); ++i)
    if (config.observers[i].name == name) spec = &config.observers[index = i];
  if (!spec) throw std::runtime_error("no observer " + name);
  const auto model = sfd::nominal_model(config.plant);
  // What the firmware holds: every array rounded once to float (sfd-embed).
  sfd::ObserverGains<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::Dynamic> g{
      to_float(spec->gains.K1), to_float(spec->gains.K2), to_float(spec->gains.K3), to_float(spec->gains.K4)};
  const Mat Al = to_float(Mat(model.Al)), B = to_float(Mat(model.B)), C = to_float(Mat(model.C));
  const Eigen::Index p = C.rows();
  sfd::DynamicObserver<> obs(Al, B, C, g);

  const Samples s = make_samples(config, float_plant(config, nonlinearity));
  const FirmwareRun fw = read_firmware(output);
  if (!fw.done || int(fw.r.size()) != count * p || int(fw.y.size()) != count * p)
    throw std::runtime_error("the firmware output is incomplete");
  const auto free = sfd::free_directions(Al);
  const int status = free.count() ? check_recentred(config, index, obs, free, s, fw) : check_plain(obs, g, Al, B, C, s, fw);
  return status ? status : check_plant(nonlinearity, s, fw);
}

/// One function of the firmware, from `nm -S`: address range and size.
struct Symbol {
  std::uint32_t address = 0, size = 0;
};

int report(const char* nm_path, const char* trace_path) {
  std::ifstream nm(nm_path);
  if (!nm) throw std::runtime_error(std::string("cannot read ") + nm_path);
  Symbol observer_step, recentred_step, plant_step;  // Observer::step may be inlined into the re-centred one
  std::vector<std::string> forbidden;
  std::string line;
  while (std::getline(nm, line)) {
    std::istringstream ls(line);
    std::string address, size, type, name;
    ls >> address >> size >> type >> name;
    if (name.empty()) {  // an entry without a size: "address type name"
      name = type;
      type = size;
      size = "0";
    }
    // Heap and exception machinery must not be linked at all.
    for (const char* bad : {"malloc", "free", "_Znwj", "_Znaj", "_ZdlPv", "_ZdaPv", "__cxa_throw",
                            "__cxa_allocate_exception", "__gxx_personality_v0", "_Unwind_Resume"})
      if (name == bad) forbidden.push_back(name);
    const Symbol sym{static_cast<std::uint32_t>(std::stoul(address, nullptr, 16)),
                     static_cast<std::uint32_t>(std::stoul(size, nullptr, 16))};
    if (name.rfind("_ZN3sfd8Observer", 0) == 0 && name.find("4step") != std::string::npos) observer_step = sym;
    if (name.rfind("_ZN3sfd17RecentredObserver", 0) == 0 && name.find("4step") != std::string::npos)
      recentred_step = sym;
    if (name.rfind("_ZN3sfd14PlantSimulator", 0) == 0 && name.find("4step") != std::string::npos) plant_step = sym;
  }
  if (!forbidden.empty()) {
    for (const auto& f : forbidden) std::printf("FAIL: the firmware links %s\n", f.c_str());
    return 1;
  }
  if (!(observer_step.size || recentred_step.size) || !plant_step.size) throw std::runtime_error("step functions not found in the nm output");
  // Each trace line is one executed instruction (QEMU -singlestep): "[.../PC/...]".
  std::ifstream trace(trace_path);
  if (!trace) throw std::runtime_error(std::string("cannot read ") + trace_path);
  std::uint64_t in_observer = 0, in_plant = 0, total = 0;
  while (std::getline(trace, line)) {
    const auto open = line.find('[');
    const auto slash = line.find('/', open);
    if (open == std::string::npos || slash == std::string::npos) continue;
    const auto pc = static_cast<std::uint32_t>(std::stoul(line.substr(slash + 1, 8), nullptr, 16));
    ++total;
    for (const Symbol& o : {observer_step, recentred_step}) in_observer += pc >= o.address && pc < o.address + o.size;
    in_plant += pc >= plant_step.address && pc < plant_step.address + plant_step.size;
  }
  std::printf("code: Observer::step %u bytes, PlantSimulator::step %u bytes; no malloc, operator new or "
              "__cxa_throw linked\n",
              observer_step.size + recentred_step.size, plant_step.size);
  std::printf("instructions per sample (QEMU, one per trace line): observer %.1f, plant %.1f (%llu in the whole run)\n",
              double(in_observer) / count, double(in_plant) / count, static_cast<unsigned long long>(total));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const std::string mode = argc > 1 ? argv[1] : "";
    if ((mode == "samples" && argc == 6) || (mode == "check" && (argc == 7 || argc == 9))) {
      const auto config = sfd::app::load_config(argv[3]);
      count = std::min(std::stoi(argv[4]), config.samples);
    }
    if (mode == "samples" && argc == 6) return write_samples(argv[2], argv[3], argv[5]);
    if (mode == "check" && (argc == 7 || argc == 9)) {
      const int status = check(argv[2], argv[3], argv[5], argv[6]);
      return status != 0 || argc == 7 ? status : report(argv[7], argv[8]);
    }
    std::fprintf(stderr, "usage: firmware_reference samples NONLINEARITY CONFIG COUNT OUT.hpp | "
                         "check NONLINEARITY CONFIG COUNT OBSERVER QEMU_OUTPUT [NM TRACE]\n");
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "firmware_reference: %s\n", e.what());
    return 1;
  }
}
