// The gain design of docs/method.md §4: K1 by zero assignment, then the
// pole-space or gain-space search, with progress and Ctrl-C from Python.

#include <atomic>
#include <complex>
#include <mutex>

#include <nanobind/stl/complex.h>
#include <nanobind/stl/pair.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include "bindings.hpp"
#include "interruptible.hpp"
#include "objects.hpp"
#include "sfd/design/observer_design.hpp"

namespace sfd::python {

namespace {

nb::dict design_observer(const nb::dict& model, double dt, const std::vector<double>& frequencies,
                         const nb::object& disturbance_band, double fault_low, double fault_high, double rho_max,
                         const std::string& method, int starts, std::uint64_t seed, int max_evaluations,
                         double max_seconds, const nb::object& progress) {
  const Model mo = model_from(model);
  sfd::design::DesignOptions o;
  if (method == "pole") o.method = sfd::design::DesignMethod::PoleSpace;
  else if (method == "gain") o.method = sfd::design::DesignMethod::GainSpace;
  else throw sfd::Error("method", "'" + method + "' is neither 'pole' nor 'gain'");
  o.frequencies = frequencies;
  if (!disturbance_band.is_none()) {
    const auto band = nb::cast<std::pair<double, double>>(disturbance_band);
    o.disturbance_band = {band.first, band.second};
    if (band.first == 0 && band.second == 0) throw sfd::Error("disturbance_band", "(0, 0) is empty; None means [0, π/T]");
  }
  o.fault_band = {fault_low, fault_high};
  o.rho_max = rho_max;
  o.starts = starts;
  o.seed = seed;
  o.max_evaluations = max_evaluations;
  o.max_seconds = max_seconds;
  std::atomic<bool> stop{false};
  o.stop = &stop;
  std::mutex mutex;
  sfd::design::DesignProgress latest;
  bool fresh = false;
  o.progress = [&](const sfd::design::DesignProgress& p) {
    std::lock_guard<std::mutex> lock(mutex);
    latest = p;
    fresh = true;
  };
  std::function<void()> tick;
  if (!progress.is_none())
    tick = [&] {
      sfd::design::DesignProgress p;
      {
        std::lock_guard<std::mutex> lock(mutex);
        if (!fresh) return;
        p = latest;
        fresh = false;
      }
      nb::dict d;
      d["start"] = p.start;
      d["starts"] = p.starts;
      d["evaluations"] = p.evaluations;
      d["best_ratio"] = p.best_ratio;
      d["seconds"] = p.seconds;
      progress(d);
    };
  std::function<sfd::design::DesignResult()> work = [&] { return sfd::design::design_observer(mo, dt, o); };
  bool interrupted = false;
  const auto r = run_interruptible(work, stop, tick, true, &interrupted);
  nb::dict d;
  d["method"] = sfd::design::to_string(r.method);
  d["status"] = sfd::design::to_string(r.status);
  d["message"] = r.message;
  d["interrupted"] = interrupted;
  const bool have = r.gains.K4.size() > 0 || r.gains.K1.size() > 0;
  d["gains"] = have ? nb::object(to_dict(r.gains)) : nb::object(nb::none());
  d["frequencies"] = r.frequencies;
  std::vector<std::complex<double>> poles(r.poles.data(), r.poles.data() + r.poles.size());
  d["poles"] = poles;
  d["index"] = have ? nb::object(to_dict(r.index)) : nb::object(nb::none());
  d["limit"] = to_dict(r.limit);
  d["no_bound"] = r.no_bound;
  d["ratio"] = r.ratio;
  d["warnings"] = r.warnings;
  d["spectral_radius"] = r.spectral_radius;
  d["evaluations"] = r.evaluations;
  d["best_start"] = r.best_start;
  d["seconds"] = r.seconds;
  return d;
}

}  // namespace

void bind_design(nb::module_& m) {
  m.def("design_observer", &design_observer, nb::arg("model"), nb::arg("dt"), nb::arg("frequencies"),
        nb::arg("disturbance_band").none(), nb::arg("fault_low"), nb::arg("fault_high"), nb::arg("rho_max"),
        nb::arg("method"), nb::arg("starts"), nb::arg("seed"), nb::arg("max_evaluations"), nb::arg("max_seconds"),
        nb::arg("progress").none());
}

}  // namespace sfd::python
