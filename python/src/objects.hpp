#pragma once
/// \file objects.hpp
/// sfd's C++ objects as the plain dicts of numpy arrays that the Python
/// classes (sfd/_models.py) are built from, and back.

#include <string>

#include <nanobind/eigen/dense.h>
#include <nanobind/nanobind.h>
#include <nlohmann/json.hpp>

#include "sfd/band_extremum.hpp"
#include "sfd/error_dynamics.hpp"
#include "sfd/evaluation.hpp"
#include "sfd/indices.hpp"
#include "sfd/observer_synthesis.hpp"
#include "sfd/plant.hpp"
#include "sfd/state_space.hpp"
#include "sfd_app/config.hpp"

namespace sfd::python {

namespace nb = nanobind;
using Plant = sfd::app::Plant;

inline Eigen::MatrixXd matrix(const nb::dict& d, const char* key) { return nb::cast<Eigen::MatrixXd>(d[key]); }

inline Plant plant_from(const nb::dict& d) {
  Plant p;
  p.A11 = matrix(d, "A11");
  p.B11 = matrix(d, "B11");
  const Eigen::MatrixXd C1 = matrix(d, "C1"), B22 = matrix(d, "B22");
  if (C1.rows() != 1) throw sfd::Error("C1", "must be one row (the nonlinearity's input x = C1 x1)");
  if (B22.cols() != 1) throw sfd::Error("B22", "must be one column (the nonlinearity's output v enters L2 through it)");
  p.C1 = C1.row(0);
  p.B22 = B22.col(0);
  p.A22 = matrix(d, "A22");
  p.C2 = matrix(d, "C2");
  // The nonlinearity arrives as the JSON text of a configuration's "nonlinearity" object,
  // so Python and the tools read it with one parser.
  p.nonlinearity = app::nonlinearity(nlohmann::json::parse(nb::cast<std::string>(d["nonlinearity"])), "nonlinearity");
  p.mu_l = nb::cast<double>(d["mu_l"]);
  p.dA = matrix(d, "dA");
  p.dB = matrix(d, "dB");
  p.E = matrix(d, "E");
  p.Dd = matrix(d, "Dd");
  p.Bf = matrix(d, "Bf");
  p.Df = matrix(d, "Df");
  p.validate();
  return p;
}

inline nb::dict to_dict(const Plant& p) {
  nb::dict d;
  d["A11"] = p.A11;
  d["B11"] = p.B11;
  d["C1"] = Eigen::MatrixXd(p.C1);
  d["A22"] = p.A22;
  d["B22"] = Eigen::MatrixXd(p.B22);
  d["C2"] = p.C2;
  d["nonlinearity"] = app::nonlinearity_json(p.nonlinearity).dump();
  d["mu_l"] = p.mu_l;
  d["dA"] = p.dA;
  d["dB"] = p.dB;
  d["E"] = p.E;
  d["Dd"] = p.Dd;
  d["Bf"] = p.Bf;
  d["Df"] = p.Df;
  return d;
}

inline DynamicModel model_from(const nb::dict& d) {
  DynamicModel m;
  m.Al = matrix(d, "Al");
  m.B = matrix(d, "B");
  m.C = matrix(d, "C");
  m.Bd = matrix(d, "Bd");
  m.Dd = matrix(d, "Dd");
  m.Bf = matrix(d, "Bf");
  m.Df = matrix(d, "Df");
  const auto n = m.Al.rows(), p = m.C.rows();
  detail::check_matrix("Al", m.Al, n, n);
  detail::check_matrix("B", m.B, n, m.B.cols());
  detail::check_matrix("C", m.C, p, n);
  detail::check_matrix("Bd", m.Bd, n, m.Bd.cols());
  detail::check_matrix("Dd", m.Dd, p, m.Bd.cols());
  detail::check_matrix("Bf", m.Bf, n, m.Bf.cols());
  detail::check_matrix("Df", m.Df, p, m.Bf.cols());
  return m;
}

inline nb::dict to_dict(const DynamicModel& m) {
  nb::dict d;
  d["Al"] = m.Al;
  d["B"] = m.B;
  d["C"] = m.C;
  d["Bd"] = m.Bd;
  d["Dd"] = m.Dd;
  d["Bf"] = m.Bf;
  d["Df"] = m.Df;
  return d;
}

inline DynamicGains gains_from(const nb::dict& d) {
  DynamicGains g;
  g.K1 = matrix(d, "K1");
  g.K2 = matrix(d, "K2");
  g.K3 = matrix(d, "K3");
  g.K4 = matrix(d, "K4");
  return g;
}

inline nb::dict to_dict(const DynamicGains& g) {
  nb::dict d;
  d["K1"] = g.K1;
  d["K2"] = g.K2;
  d["K3"] = g.K3;
  d["K4"] = g.K4;
  return d;
}

inline nb::dict to_dict(const sfd::ErrorDynamics<double>& e) {
  nb::dict d;
  d["A"] = e.A;
  d["Bd"] = e.Bd;
  d["Bf"] = e.Bf;
  d["C"] = e.C;
  d["Dd"] = e.Dd;
  d["Df"] = e.Df;
  return d;
}

inline const char* to_string(sfd::ExtremumStatus s) {
  switch (s) {
    case sfd::ExtremumStatus::Converged: return "converged";
    case sfd::ExtremumStatus::Unstable: return "unstable";
    case sfd::ExtremumStatus::Infinite: return "infinite";
  }
  return "?";
}

inline nb::dict to_dict(const sfd::BandExtremum& e) {
  nb::dict d;
  d["value"] = e.value;
  d["omega"] = e.omega;
  d["omega_accuracy"] = e.omega_accuracy;
  d["value_accuracy"] = e.value_accuracy;
  d["evaluations"] = e.evaluations;
  d["status"] = to_string(e.status);
  d["certified"] = e.certified;
  return d;
}

inline nb::dict to_dict(const sfd::PerformanceIndex& p) {
  nb::dict d;
  d["hinf"] = to_dict(p.hinf);
  d["hminus"] = to_dict(p.hminus);
  d["J"] = p.J;
  return d;
}

inline nb::dict to_dict(const sfd::AlarmRates& a) {
  nb::dict d;
  d["faulty"] = a.faulty;
  d["missed"] = a.missed;
  d["fault_free"] = a.fault_free;
  d["false_alarms"] = a.false_alarms;
  return d;
}

inline nb::dict to_dict(const sfd::FaultEvent& e) {
  nb::dict d;
  d["channel"] = e.channel;
  d["onset"] = e.onset;
  d["end"] = e.end;
  d["detected"] = e.detected;
  d["first_alarm"] = e.detected ? nb::object(nb::int_(e.first_alarm)) : nb::none();
  d["confirmed"] = e.confirmed;
  d["confirmed_alarm"] = e.confirmed ? nb::object(nb::int_(e.confirmed_alarm)) : nb::none();
  d["masked"] = e.masked;
  return d;
}

}  // namespace sfd::python
