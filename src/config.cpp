#include "sfd_app/config.hpp"
#include "sfd_app/event_text.hpp"

#include <algorithm>
#include <cstdlib>
#include <charconv>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <initializer_list>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "sfd/band.hpp"
#include "sfd/zero_assignment.hpp"
#include "sfd_app/csv.hpp"
#include "sfd_app/fingerprint.hpp"
#include "sfd_app/onsets.hpp"
#include "sfd_app/records.hpp"
#include "sfd_app/simulation.hpp"

namespace sfd::app {
namespace {

using json = nlohmann::json;
using detail::raise;

/// A JSON value as an error message quotes it: at most 40 characters of it.
std::string shown(const json& j) { return excerpt(j.dump()); }

std::string join(const std::string& a, const std::string& b) { return a.empty() ? b : a + "." + b; }
std::string index(const std::string& a, std::size_t i) { return a + "[" + std::to_string(i) + "]"; }

const json& require(const json& obj, const std::string& where, const char* key) {
  if (!obj.is_object()) raise(where, "must be a JSON object");
  auto it = obj.find(key);
  if (it == obj.end()) raise(join(where, key), "missing");
  return *it;
}

/// Edit distance, for "did you mean" on a misspelt key.
std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (std::tolower(a[i - 1]) == std::tolower(b[j - 1]) ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

/// Every key of `obj` must be one of `known`: a misspelt key is an error
/// naming its path and the nearest known key, never silently ignored.
void only_keys(const json& obj, const std::string& where, std::initializer_list<const char*> known) {
  if (!obj.is_object()) return;
  for (auto it = obj.begin(); it != obj.end(); ++it) {
    const std::string& key = it.key();
    if (std::any_of(known.begin(), known.end(), [&](const char* k) { return key == k; })) continue;
    const char* nearest = nullptr;
    std::size_t best = std::max<std::size_t>(2, key.size() / 3) + 1;  // a suggestion close enough to be the intended key
    for (const char* k : known)
      if (const std::size_t d = edit_distance(key, k); d < best) best = d, nearest = k;
    raise(join(where, excerpt(key)), "unknown key", nearest ? std::string("; did you mean '") + nearest + "'?" : std::string());
  }
}

const json* optional(const json& obj, const char* key) {
  auto it = obj.find(key);
  return it == obj.end() ? nullptr : &*it;
}

double number(const json& j, const std::string& field) {
  if (!j.is_number()) raise(field, "must be a number, got ", shown(j));
  const double v = j.get<double>();
  if (!std::isfinite(v)) raise(field, "must be finite, got ", v);
  return v;
}

double number(const json& obj, const std::string& where, const char* key) {
  return number(require(obj, where, key), join(where, key));
}

double number_or(const json& obj, const std::string& where, const char* key, double fallback) {
  const json* j = optional(obj, key);
  return j ? number(*j, join(where, key)) : fallback;
}

long long integer(const json& j, const std::string& field, long long lo, long long hi) {
  if (!j.is_number_integer() && !(j.is_number() && std::floor(j.get<double>()) == j.get<double>()))
    raise(field, "must be an integer, got ", shown(j));
  const double d = j.get<double>();
  if (d < double(lo) || d > double(hi)) raise(field, "must lie in [", lo, ", ", hi, "], got ", shown(j));
  return j.is_number_unsigned() ? static_cast<long long>(j.get<unsigned long long>()) : j.get<long long>();
}

long long integer_or(const json& obj, const char* key, long long fallback, long long lo, long long hi) {
  const json* j = optional(obj, key);
  return j ? integer(*j, key, lo, hi) : fallback;
}

/// A name that becomes part of a file name, a CSV header or a C++ comment.
std::string name(const json& obj, const std::string& where, const char* key) {
  const json& j = require(obj, where, key);
  if (!j.is_string()) raise(join(where, key), "must be a string");
  const std::string n = j.get<std::string>();
  check_name(n, join(where, key));
  return n;
}

std::string text_field(const json& obj, const std::string& where, const char* key) {
  const json& j = require(obj, where, key);
  if (!j.is_string() || j.get<std::string>().empty()) raise(join(where, key), "must be a non-empty string");
  return j.get<std::string>();
}

/// A matrix is an array of rows; a flat array is a column vector (or a row
/// vector where `flat_is_row`).
MatrixXd matrix(const json& j, const std::string& field, bool flat_is_row = false) {
  if (!j.is_array()) raise(field, "must be an array of rows or a flat array, got ", shown(j));
  if (j.empty()) return MatrixXd(flat_is_row ? 1 : 0, 0);
  if (!j.front().is_array()) {
    VectorXd v(static_cast<Eigen::Index>(j.size()));
    for (std::size_t i = 0; i < j.size(); ++i) v(Eigen::Index(i)) = number(j[i], index(field, i));
    return flat_is_row ? MatrixXd(v.transpose()) : MatrixXd(v);
  }
  const std::size_t cols = j.front().size();
  MatrixXd M(Eigen::Index(j.size()), Eigen::Index(cols));
  for (std::size_t r = 0; r < j.size(); ++r) {
    if (!j[r].is_array()) raise(index(field, r), "must be an array (a row)");
    if (j[r].size() != cols) raise(index(field, r), "has ", j[r].size(), " entries, row 0 has ", cols);
    for (std::size_t c = 0; c < cols; ++c) M(Eigen::Index(r), Eigen::Index(c)) = number(j[r][c], index(index(field, r), c));
  }
  return M;
}

MatrixXd matrix_or_zero(const json& obj, const std::string& where, const char* key, Eigen::Index rows,
                        Eigen::Index cols) {
  const json* j = optional(obj, key);
  return j ? matrix(*j, join(where, key)) : MatrixXd::Zero(rows, cols);
}

void expect_shape(const MatrixXd& M, const std::string& field, Eigen::Index rows, Eigen::Index cols,
                  const char* why) {
  if (M.rows() != rows || M.cols() != cols)
    raise(field, "expected ", rows, "x", cols, " (", why, "), got ", M.rows(), "x", M.cols());
}

Signal signal(const json& j, const std::string& field, const std::filesystem::path& base, int samples) {
  Signal s;
  if (!j.is_object()) raise(field, "must be an object with a \"type\"");
  only_keys(j, field, {"type", "enabled", "value", "amplitude", "frequency", "phase", "offset", "low", "high", "file", "column"});
  if (const json* en = optional(j, "enabled")) {
    if (!en->is_boolean()) raise(join(field, "enabled"), "must be true or false");
    if (!en->get<bool>()) return s;
  }
  const std::string type = text_field(j, field, "type");
  if (type == "off") {
    only_keys(j, field, {"type", "enabled"});
    s.kind = Signal::Kind::Off;
  } else if (type == "constant") {
    s.kind = Signal::Kind::Constant;
    only_keys(j, field, {"type", "enabled", "value"});
    s.value = number(j, field, "value");
  } else if (type == "sine") {
    s.kind = Signal::Kind::Sine;
    only_keys(j, field, {"type", "enabled", "amplitude", "frequency", "phase", "offset"});
    s.amplitude = number(j, field, "amplitude");
    s.frequency = number(j, field, "frequency");
    s.phase = number_or(j, field, "phase", 0.0);
    s.offset = number_or(j, field, "offset", 0.0);
  } else if (type == "uniform") {
    s.kind = Signal::Kind::Uniform;
    only_keys(j, field, {"type", "enabled", "low", "high"});
    s.low = number(j, field, "low");
    s.high = number(j, field, "high");
    if (!(s.low <= s.high)) raise(join(field, "high"), "must be >= low (", s.low, "), got ", s.high);
  } else if (type == "csv") {
    s.kind = Signal::Kind::Csv;
    only_keys(j, field, {"type", "enabled", "file", "column"});
    std::filesystem::path file = text_field(j, field, "file");
    // A configuration may come from someone else (a fleet's workers): it names files
    // beside it or below, never any file the user can read.
    const std::filesystem::path root = base.empty() ? std::filesystem::path(".") : base;
    const std::filesystem::path inside = (root / file).lexically_normal().lexically_relative(root.lexically_normal());
    const bool escapes = file.is_absolute() || inside.empty() || *inside.begin() == "..";
    const char* anywhere = std::getenv("SFD_CONFIG_FILES_ANYWHERE");
    if (escapes && !(anywhere && std::string(anywhere) == "1"))
      raise(join(field, "file"), "'", file.string(), "' lies outside the configuration's folder (",
            root.string(), "): a configuration reads only files beside it or below; "
            "copy or link the data there, or set SFD_CONFIG_FILES_ANYWHERE=1");
    if (file.is_relative()) file = base / file;
    const std::string column = text_field(j, field, "column");
    const CsvTable t = read_csv(file);
    s.samples = t.columns[t.column_index(column, join(field, "column"))];
    s.source = file.string() + ":" + column;
    s.file = file;
    if (s.samples.size() < std::size_t(samples))
      raise(join(field, "file"), s.source, " has ", s.samples.size(), " rows, the run needs ", samples);
  } else {
    raise(join(field, "type"), "unknown signal type '", type, "' (off, constant, sine, uniform, csv)");
  }
  return s;
}

std::vector<NamedSignal> signals(const json& j, const std::string& field, const std::filesystem::path& base,
                                 int samples) {
  if (!j.is_array()) raise(field, "must be an array of {\"name\", \"signal\"}");
  std::vector<NamedSignal> out;
  std::set<std::string> seen;
  for (std::size_t i = 0; i < j.size(); ++i) {
    const std::string where = index(field, i);
    only_keys(j[i], where, {"name", "signal"});
    NamedSignal ns{name(j[i], where, "name"), signal(require(j[i], where, "signal"), join(where, "signal"), base, samples)};
    if (!seen.insert(ns.name).second) raise(join(where, "name"), "duplicate name '", ns.name, "'");
    out.push_back(std::move(ns));
  }
  return out;
}

/// A flat array of numbers.
VectorXd numbers(const json& j, const std::string& field) {
  if (!j.is_array() || (!j.empty() && j.front().is_array())) raise(field, "must be a flat array of numbers, got ", shown(j));
  return matrix(j, field);
}

/// Parameters as parsed, checked at once so a range error names the key the user wrote.
template <typename Params>
Params checked(Params p, const std::string& where) {
  if (const Problem e = p.check()) throw Error(join(where, e.field), describe(e));
  return p;
}

BacklashParams<double> backlash(const json& b, const std::string& where, bool typed) {
  if (typed) only_keys(b, where, {"type", "m1", "m2", "D1", "D2", "v0"});
  else only_keys(b, where, {"m1", "m2", "D1", "D2", "v0"});
  BacklashParams<double> p;
  p.m1 = number(b, where, "m1");
  p.m2 = number(b, where, "m2");
  p.D1 = number(b, where, "D1");
  p.D2 = number(b, where, "D2");
  p.v0 = number_or(b, where, "v0", 0.0);
  return checked(p, where);
}

}  // namespace

AnyNonlinearityParams<double> nonlinearity(const json& j, const std::string& where) {
  if (!j.is_object()) raise(where, "must be a JSON object with a \"type\"");
  const json& t = require(j, where, "type");
  if (!t.is_string()) raise(join(where, "type"), "must be a string");
  const std::string type = t.get<std::string>();
  if (type == BacklashParams<double>::name) return backlash(j, where, true);
  if (type == DeadZoneParams<double>::name) {
    only_keys(j, where, {"type", "right", "left", "m_right", "m_left"});
    DeadZoneParams<double> p;
    p.right = number(j, where, "right");
    p.left = number(j, where, "left");
    p.m_right = number_or(j, where, "m_right", 1.0);
    p.m_left = number_or(j, where, "m_left", 1.0);
    return checked(p, where);
  }
  if (type == SaturationParams<double>::name || type == TanhSaturationParams<double>::name) {
    only_keys(j, where, {"type", "lower", "upper", "slope"});
    const double lower = number(j, where, "lower"), upper = number(j, where, "upper");
    const double slope = number_or(j, where, "slope", 1.0);
    if (type == SaturationParams<double>::name) return checked(SaturationParams<double>{lower, upper, slope}, where);
    return checked(TanhSaturationParams<double>{lower, upper, slope}, where);
  }
  if (type == PrandtlIshlinskiiParams<double>::name) {
    only_keys(j, where, {"type", "p0", "radii", "weights", "initial"});
    PrandtlIshlinskiiParams<double> p;
    p.p0 = number_or(j, where, "p0", 0.0);
    p.radii = numbers(require(j, where, "radii"), join(where, "radii"));
    p.weights = numbers(require(j, where, "weights"), join(where, "weights"));
    if (p.weights.size() != p.radii.size())
      raise(join(where, "weights"), "has ", p.weights.size(), " entries, radii has ", p.radii.size());
    if (const json* init = optional(j, "initial")) {
      p.initial = numbers(*init, join(where, "initial"));
      if (p.initial.size() != p.radii.size())
        raise(join(where, "initial"), "has ", p.initial.size(), " entries, radii has ", p.radii.size());
    } else {
      p.initial = VectorXd::Zero(p.radii.size());
    }
    return checked(p, where);
  }
  raise(join(where, "type"), "unknown nonlinearity '", excerpt(type),
        "' (backlash, dead_zone, saturation, tanh_saturation, prandtl_ishlinskii)");
}

json nonlinearity_json(const AnyNonlinearityParams<double>& params) {
  json j = std::visit(
      [](const auto& p) -> json {
        using P = std::decay_t<decltype(p)>;
        if constexpr (std::is_same_v<P, BacklashParams<double>>)
          return {{"m1", p.m1}, {"m2", p.m2}, {"D1", p.D1}, {"D2", p.D2}, {"v0", p.v0}};
        else if constexpr (std::is_same_v<P, DeadZoneParams<double>>)
          return {{"right", p.right}, {"left", p.left}, {"m_right", p.m_right}, {"m_left", p.m_left}};
        else if constexpr (std::is_same_v<P, PrandtlIshlinskiiParams<double>>)
          return {{"p0", p.p0},
                  {"radii", std::vector<double>(p.radii.begin(), p.radii.end())},
                  {"weights", std::vector<double>(p.weights.begin(), p.weights.end())},
                  {"initial", std::vector<double>(p.initial.begin(), p.initial.end())}};
        else
          return {{"lower", p.lower}, {"upper", p.upper}, {"slope", p.slope}};
      },
      params.value);
  j["type"] = params.type_name();
  return j;
}

namespace {

/// The plant section; *fit_mu_l tells whether "mu_l" is "fit" (then mu_l is left at 1 here).
Plant plant(const json& j, const std::string& where, bool* fit_mu_l) {
  only_keys(j, where,
            {"A11", "B11", "C1", "A22", "B22", "C2", "nonlinearity", "backlash", "mu_l", "dA", "dB", "E", "Dd", "Bf", "Df"});
  Plant p;
  p.A11 = matrix(require(j, where, "A11"), join(where, "A11"));
  p.B11 = matrix(require(j, where, "B11"), join(where, "B11"));
  p.C1 = matrix(require(j, where, "C1"), join(where, "C1"), /*flat_is_row=*/true);
  p.A22 = matrix(require(j, where, "A22"), join(where, "A22"));
  p.B22 = matrix(require(j, where, "B22"), join(where, "B22"));
  p.C2 = matrix(require(j, where, "C2"), join(where, "C2"), /*flat_is_row=*/true);
  const json* general = optional(j, "nonlinearity");
  const json* legacy = optional(j, "backlash");
  if (general && legacy) raise(join(where, "backlash"), "give either nonlinearity or backlash, not both");
  if (!general && !legacy) raise(join(where, "nonlinearity"), "missing (or give backlash, as before)");
  p.nonlinearity = general ? nonlinearity(*general, join(where, "nonlinearity"))
                           : AnyNonlinearityParams<double>(backlash(*legacy, join(where, "backlash"), false));
  // Without mu_l, "backlash" keeps its old default 1, and a "nonlinearity" is fitted.
  const json* mu = optional(j, "mu_l");
  *fit_mu_l = mu ? mu->is_string() && mu->get<std::string>() == "fit" : general != nullptr;
  if (mu && mu->is_string() && !*fit_mu_l)
    raise(join(where, "mu_l"), "must be a number or \"fit\", got ", shown(*mu));
  if (!*fit_mu_l) p.mu_l = number_or(j, where, "mu_l", 1.0);
  return p;
}

DynamicGains gains(const json& j, const std::string& where, double T) {
  DynamicGains g;
  if (optional(j, "L")) {
    for (const char* k : {"K1", "K1_frequencies", "K2", "K3", "K4"})
      if (optional(j, k)) raise(join(where, k), "give either L (conventional observer) or K1…K4, not both");
    g = DynamicGains::conventional(matrix(j["L"], join(where, "L")));
    return g;
  }
  const json* k1 = optional(j, "K1");
  const json* k1f = optional(j, "K1_frequencies");
  if (k1 && k1f) raise(join(where, "K1"), "give K1 or K1_frequencies, not both");
  if (k1) {
    g.K1 = matrix(*k1, join(where, "K1"));
  } else if (k1f) {
    if (!k1f->is_array()) raise(join(where, "K1_frequencies"), "must be an array of rad/s values");
    std::vector<double> w;
    for (std::size_t i = 0; i < k1f->size(); ++i) w.push_back(number((*k1f)[i], index(join(where, "K1_frequencies"), i)));
    try {
      g.K1 = zero_assignment_K1(w, T);
    } catch (const Error& e) {
      throw e.within(where);
    }
  } else {
    raise(join(where, "K1"), "missing (give K1, K1_frequencies, or L for a conventional observer)");
  }
  g.K2 = matrix(require(j, where, "K2"), join(where, "K2"));
  g.K3 = matrix(require(j, where, "K3"), join(where, "K3"));
  g.K4 = matrix(require(j, where, "K4"), join(where, "K4"));
  if (g.K1.size() == 0) {  // m = 0 (a conventional observer's file): K2 and K3 have no entries
    for (const auto& [key, M] : {std::pair<const char*, const MatrixXd&>{"K2", g.K2}, {"K3", g.K3}})
      if (M.size() > 0) raise(join(where, key), "must be empty when K1 is (m = 0, the conventional observer)");
    return DynamicGains::conventional(g.K4);
  }
  return g;
}

void check_gains(const DynamicGains& g, const std::string& where, Eigen::Index n, Eigen::Index p) {
  const Eigen::Index m = g.K1.rows();
  if (m == 0) {  // the conventional observer: only L was given
    expect_shape(g.K4, join(where, "L"), n, p, "n x p");
    return;
  }
  expect_shape(g.K1, join(where, "K1"), m, m, "m x m");
  expect_shape(g.K2, join(where, "K2"), m, p, "m x p");
  expect_shape(g.K3, join(where, "K3"), n, m, "n x m");
  expect_shape(g.K4, join(where, "K4"), n, p, "n x p");
}

FaultSegment segment(const json& j, const std::string& where, int samples) {
  only_keys(j, where, {"from", "to", "value", "start", "end"});
  FaultSegment s;
  s.from = int(integer(require(j, where, "from"), join(where, "from"), 0, samples - 1));
  s.to = int(integer(require(j, where, "to"), join(where, "to"), 0, samples - 1));
  if (s.to < s.from) raise(join(where, "to"), "must be >= from (", s.from, "), got ", s.to);
  if (const json* v = optional(j, "value")) {
    if (optional(j, "start") || optional(j, "end")) raise(join(where, "value"), "give value, or start and end");
    s.start = s.end = number(*v, join(where, "value"));
  } else {
    s.start = number(j, where, "start");
    s.end = number(j, where, "end");
  }
  return s;
}

Scenario scenario(const json& j, const std::string& where, const std::vector<std::string>& fault_names, int samples) {
  only_keys(j, where, {"name", "description", "threshold", "faults", "reference", "onsets", "onset_draw"});
  Scenario s;
  s.name = name(j, where, "name");
  if (const json* refs = optional(j, "reference")) {
    if (!refs->is_object()) raise(join(where, "reference"), "must be an object {label: {\"missed\", \"false\"}} in percent");
    for (auto it = refs->begin(); it != refs->end(); ++it) {
      const std::string rw = join(join(where, "reference"), it.key());
      only_keys(it.value(), rw, {"missed", "false"});
      s.references.push_back({it.key(), number(it.value(), rw, "missed"), number(it.value(), rw, "false")});
    }
  }
  const json& t = require(j, where, "threshold");
  const std::string tw = join(where, "threshold");
  if (t.is_object()) {
    only_keys(t, tw, {"false_rate", "max_factor", "seeds"});
    const bool rate = optional(t, "false_rate") != nullptr, peak = optional(t, "max_factor") != nullptr;
    if (rate == peak) raise(tw, "give a number, {\"false_rate\": x} or {\"max_factor\": x}");
    s.rule.kind = rate ? ThresholdRule::Kind::FalseRate : ThresholdRule::Kind::PeakFactor;
    s.rule.value = number(t, tw, rate ? "false_rate" : "max_factor");
    if (rate && !(s.rule.value >= 0 && s.rule.value < 1)) raise(join(tw, "false_rate"), "must lie in [0, 1), got ", s.rule.value);
    if (peak && !(s.rule.value > 0)) raise(join(tw, "max_factor"), "must be > 0, got ", s.rule.value);
    if (const json* seeds = optional(t, "seeds")) {
      if (!seeds->is_array() || seeds->empty()) raise(join(tw, "seeds"), "must be a non-empty array of noise seeds");
      for (std::size_t i = 0; i < seeds->size(); ++i)
        s.rule.seeds.push_back(std::uint64_t(integer((*seeds)[i], index(join(tw, "seeds"), i), 0,
                                                     std::numeric_limits<long long>::max())));
    }
  } else {
    s.threshold = number(t, tw);
    if (s.threshold < 0) raise(tw, "must be >= 0, got ", s.threshold);
    s.rule.value = s.threshold;
  }
  s.faults.resize(fault_names.size());
  const json* f = optional(j, "faults");
  if (!f) return s;
  if (!f->is_object()) raise(join(where, "faults"), "must be an object {fault name: [segments]}");
  for (auto it = f->begin(); it != f->end(); ++it) {
    const std::string fw = join(join(where, "faults"), it.key());
    std::size_t c = 0;
    while (c < fault_names.size() && fault_names[c] != it.key()) ++c;
    if (c == fault_names.size()) raise(fw, "no fault named '", it.key(), "' in \"faults\"");
    if (!it.value().is_array()) raise(fw, "must be an array of segments");
    for (std::size_t i = 0; i < it.value().size(); ++i) s.faults[c].push_back(segment(it.value()[i], index(fw, i), samples));
  }
  if (const json* o = optional(j, "onsets")) {
    const std::string ow = join(where, "onsets");
    if (!o->is_array() || o->size() != 2) raise(ow, "must be [first, last]: the samples the fault pattern's first onset can come at");
    s.onsets = std::array<int, 2>{int(integer((*o)[0], index(ow, 0), 0, samples - 1)),
                                  int(integer((*o)[1], index(ow, 1), 0, samples - 1))};
    if ((*s.onsets)[0] > (*s.onsets)[1]) raise(ow, "first ", (*s.onsets)[0], " is after last ", (*s.onsets)[1]);
  }
  if (const json* d = optional(j, "onset_draw")) {
    const std::string dw = join(where, "onset_draw");
    if (!d->is_string() || (*d != "pattern" && *d != "each_fault"))
      raise(dw, "must be \"pattern\" (the whole fault pattern moved by one shift) or \"each_fault\" (each fault "
                "channel moved by its own), got ", shown(*d));
    s.onset_draw = *d == "each_fault" ? Scenario::OnsetDraw::EachFault : Scenario::OnsetDraw::Pattern;
  }
  return s;
}

/// Deeper than any configuration or gains file: a limit that keeps a hostile
/// file from exhausting the stack (parsing is iterative, but printing and
/// destroying deep values are not).
constexpr int max_nesting = 32;

json parse(const std::string& text, const std::string& where) {
  try {
    return json::parse(text, [&](int depth, json::parse_event_t, json&) {
      if (depth > max_nesting) raise(where, "nested deeper than ", max_nesting, " levels: not a file of sfd");
      return true;
    });
  } catch (const json::parse_error& e) {
    raise(where, "malformed JSON: ", printable(e.what()));
  } catch (const json::exception& e) {  // e.g. 1e999: JSON has no infinities, so this is a bad number
    raise(where, "not a finite number in the JSON: ", printable(e.what()));
  }
}

/// A configuration, gains or thresholds file, read whole up to a bound: a
/// file that never ends (a device, a FIFO fed forever) is refused, not read
/// until memory runs out. Signals' CSV files are read apart, row by row.
constexpr std::size_t max_file_bytes = std::size_t(64) << 20;

std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) raise(path.string(), "cannot open file");
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) raise(path.string(), "is a folder, not a file");
  std::string text;
  char chunk[65536];
  while (in.read(chunk, sizeof chunk) || in.gcount() > 0) {
    text.append(chunk, std::size_t(in.gcount()));
    if (text.size() > max_file_bytes)
      raise(path.string(), "is larger than ", max_file_bytes >> 20, " MiB: not a configuration, gains or thresholds file");
  }
  if (in.bad()) raise(path.string(), "cannot read file");
  return text;
}

DesignSection design_section(const json& j, double T) {
  only_keys(j, "design", {"frequencies", "peaks", "identify_with", "fault_band", "disturbance_band", "rho_max", "method",
                          "notches", "starts", "seed", "max_evaluations"});
  DesignSection d;
  const std::string w = "design";
  if (!j.is_object()) raise(w, "must be an object");
  if (const json* f = optional(j, "frequencies")) {
    if (!f->is_array()) raise(join(w, "frequencies"), "must be an array of rad/s values");
    for (std::size_t i = 0; i < f->size(); ++i) d.frequencies.push_back(number((*f)[i], index(join(w, "frequencies"), i)));
  }
  d.peaks = int(integer_or(j, "peaks", d.peaks, 1, 32));
  if (const json* o = optional(j, "identify_with")) {
    if (!o->is_string()) raise(join(w, "identify_with"), "must be an observer name");
    d.identify_with = o->get<std::string>();
  }
  auto band = [&](const char* key, FrequencyBand& into) {
    const json* b = optional(j, key);
    if (!b) return;
    if (!b->is_array() || b->size() != 2) raise(join(w, key), "must be [low, high] in rad/s");
    into.low = number((*b)[0], index(join(w, key), 0));
    into.high = number((*b)[1], index(join(w, key), 1));
  };
  d.disturbance_band = FrequencyBand::full(T);
  band("fault_band", d.fault_band);
  band("disturbance_band", d.disturbance_band);
  d.rho_max = number_or(j, w, "rho_max", d.rho_max);
  if (const json* m = optional(j, "method")) {
    if (!m->is_string() || (m->get<std::string>() != "pole" && m->get<std::string>() != "gain" &&
                            m->get<std::string>() != "gain-gradient"))
      raise(join(w, "method"), "must be \"pole\", \"gain\" or \"gain-gradient\", got ", shown(*m));
    d.method = m->get<std::string>();
  }
  if (const json* m = optional(j, "notches")) {
    if (!m->is_string() || (m->get<std::string>() != "every-output" && m->get<std::string>() != "one-combination"))
      raise(join(w, "notches"), "must be \"every-output\" or \"one-combination\", got ", shown(*m));
    d.notches = m->get<std::string>();
  }
  if (optional(j, "starts")) d.starts = int(integer_or(j, "starts", 8, 1, 1000));
  d.seed = std::uint64_t(integer_or(j, "seed", 1, 0, std::numeric_limits<long long>::max()));
  d.max_evaluations = int(integer_or(j, "max_evaluations", d.max_evaluations, 1, 100000000));
  return d;
}

}  // namespace

void check_name(const std::string& name, const std::string& field) {
  const bool ok = !name.empty() && name.size() <= 64 && name[0] != '.' && name[0] != '-' &&
                  std::all_of(name.begin(), name.end(), [](char c) {
                    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.' || c == '+';
                  });
  if (!ok)
    raise(field, "'", excerpt(name), "' is not a name: 1 to 64 letters, digits and _ - . + (not starting with . or -), "
          "as names become file names, CSV columns and code comments");
}

std::string name_from_file(const std::filesystem::path& file) {
  std::string out;
  for (char c : file.stem().string().substr(0, 64))
    out += std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.' || c == '+' ? c : '_';
  if (out.empty() || out[0] == '.' || out[0] == '-') out.insert(out.begin(), '_');
  return out.substr(0, 64);
}

namespace {

/// The gains of a gains file for configuration `c`. A mu_l stored with them
/// fixes the observer's model: a fitted mu_l of the configuration gives way to
/// it; a mu_l the configuration states, or another gains file's, conflicts.
DynamicGains gains_for(Config& c, const std::filesystem::path& file) {
  const std::string where = file.string();
  const std::string text = read_file(file);
  const json j = parse(text, where);
  if (const json* m = j.is_object() ? optional(j, "mu_l") : nullptr) {
    const double stored = number(*m, join(where, "mu_l"));
    if (stored != c.plant.mu_l) {
      auto shortest = [](double v) {
        std::string s;
        append_shortest(s, v);
        return s;
      };
      const std::string values = "mu_l = " + shortest(stored) + ", the configuration's is " + shortest(c.plant.mu_l);
      if (!c.mu_l_from_gains.empty())
        raise(join(where, "mu_l"), "the gains were designed with ", values, " from the gains file ", c.mu_l_from_gains,
              ": the observers of one run share one model; design them for one mu_l");
      if (!c.mu_l_fitted)
        raise(join(where, "mu_l"), "the gains were designed with ", values,
              " (given as plant.mu_l): set plant.mu_l to the gains' value, or \"fit\", or design again");
      c.mu_l_fit = c.plant.mu_l;
      c.plant.mu_l = stored;
    }
    if (c.mu_l_fitted && c.mu_l_from_gains.empty()) {
      if (stored == c.plant.mu_l && c.mu_l_fit == 0) c.mu_l_fit = stored;
      c.mu_l_from_gains = where;
    }
  }
  return gains_in_model_units(parse_gains_json(text, c.sample_time, where, plant_fingerprint(c.plant, c.sample_time)),
                              c.output_scales);
}

}  // namespace

void to_model_units(const Config& c, Eigen::VectorXd& y) { y.array() /= c.output_scales.array(); }

bool has_output_scales(const Eigen::VectorXd& output_scales) {
  return output_scales.size() > 0 && !(output_scales.array() == 1).all();
}

namespace {

/// K2 and K4 with column i multiplied by factor(i) (other shapes: refused by check_gains).
DynamicGains output_columns_scaled(DynamicGains g, const Eigen::VectorXd& factor) {
  for (MatrixXd* K : {&g.K2, &g.K4})
    if (K->cols() == factor.size()) *K = *K * factor.asDiagonal();
  return g;
}

}  // namespace

DynamicGains gains_in_model_units(DynamicGains g, const Eigen::VectorXd& output_scales) {
  return output_columns_scaled(std::move(g), output_scales);
}

DynamicGains gains_in_sensor_units(DynamicGains g, const Eigen::VectorXd& output_scales) {
  return output_columns_scaled(std::move(g), output_scales.cwiseInverse());
}

void add_observer_from_file(Config& c, const std::string& name, const std::filesystem::path& file) {
  check_name(name, "observer");
  for (const auto& o : c.observers)
    if (o.name == name) raise("observer", "an observer named '", name, "' exists already");
  ObserverSpec o;
  o.name = name;
  o.gains = gains_for(c, file);
  check_gains(o.gains, file.string(), c.plant.n(), c.plant.p());
  c.observers.push_back(std::move(o));
}

const Scenario& Config::scenario(const std::string& name) const {
  for (const auto& s : scenarios)
    if (s.name == name) return s;
  std::string known;
  for (const auto& s : scenarios) known += (known.empty() ? "" : ", ") + s.name;
  raise("scenario", "no scenario named '", name, "' (the file has: ", known, ")");
}

std::vector<std::filesystem::path> Config::files_read() const {
  std::vector<std::filesystem::path> files{source};
  for (const auto* list : {&inputs, &disturbances})
    for (const auto& n : *list)
      if (n.signal.kind == Signal::Kind::Csv) files.push_back(n.signal.file);
  return files;
}

void Config::disable_disturbance(const std::string& name) {
  for (auto& d : disturbances)
    if (d.name == name) {
      d.signal = Signal{};
      return;
    }
  raise("disturbance", "no disturbance named '", name, "'");
}

ContinuousBlock load_continuous_block(const std::filesystem::path& path) {
  const std::string where = path.string();
  const json root = parse(read_file(path), where);
  if (!root.is_object()) raise(where, "the top level must be a JSON object with \"A\" and \"B\"");
  only_keys(root, "", {"A", "B", "description"});
  ContinuousBlock b{matrix(require(root, "", "A"), "A"), matrix(require(root, "", "B"), "B")};
  expect_shape(b.A, "A", b.A.rows(), b.A.rows(), "square");
  expect_shape(b.B, "B", b.A.rows(), b.B.cols(), "one row per state");
  return b;
}

DynamicGains parse_gains_json(const std::string& text, double sample_time, const std::string& where,
                       const std::string& plant_fingerprint) {
  const json j = parse(text, where);
  // What sfd-design writes beside the gains is a record, not read back.
  only_keys(j, "", {"$schema", "description", "K1", "K1_frequencies", "K2", "K3", "K4", "L", "assigned_frequencies",
                    "design", "detection", "error_dynamics", "plant_fingerprint", "mu_l", "mu_l_from", "output_scales"});
  if (const json* f = optional(j, "plant_fingerprint"); f && !plant_fingerprint.empty()) {
    if (!f->is_string()) raise(where + ": plant_fingerprint", "must be a string");
    if (f->get<std::string>() != plant_fingerprint)
      raise(where + ": plant_fingerprint", "the gains were designed for another plant (", excerpt(f->get<std::string>()),
            "; this one is ", plant_fingerprint, ": its Al, B, C, output_scales, mu_l or sample_time differ). Design for this plant, or "
            "delete the key from the gains file to run them anyway");
  }
  return gains(j, where, sample_time);
}

nlohmann::json gains_record(const DynamicGains& gains, const Config& c) {
  nlohmann::json j;
  const auto in_sensor_units = gains_in_sensor_units(gains, c.output_scales);  // what a gains file holds
  j["K1"] = rows(in_sensor_units.K1);
  j["K2"] = rows(in_sensor_units.K2);
  j["K3"] = rows(in_sensor_units.K3);
  j["K4"] = rows(in_sensor_units.K4);
  if (has_output_scales(c.output_scales))
    j["output_scales"] = std::vector<double>(c.output_scales.data(), c.output_scales.data() + c.output_scales.size());
  j["mu_l"] = c.plant.mu_l;
  if (!c.mu_l_from_gains.empty()) j["mu_l_from"] = "the gains file " + c.mu_l_from_gains;
  else if (c.mu_l_fitted)
    j["mu_l_from"] = "fitted on samples " + std::to_string(c.transient) + ".." + std::to_string(mu_l_fit_last(c)) +
                     " of the fault-free run (noise seed " + std::to_string(c.noise_seed) + ")";
  else j["mu_l_from"] = "plant.mu_l of the configuration";
  j["plant_fingerprint"] = plant_fingerprint(c.plant, c.sample_time);
  j["error_dynamics"] = error_dynamics_record(sfd::error_dynamics(sfd::nominal_model(c.plant), gains), c.sample_time);
  return j;
}

std::string mu_l_note(const Config& c) {
  if (!c.mu_l_fitted) return {};
  char text[400];
  if (!c.mu_l_from_gains.empty() && c.mu_l_fit != c.plant.mu_l)
    std::snprintf(text, sizeof text,
                  "warning: mu_l = %.10g, fixed by the gains file %s (the observer's model); this configuration "
                  "would fit mu_l = %.10g (samples %d..%d)",
                  c.plant.mu_l, c.mu_l_from_gains.c_str(), c.mu_l_fit, c.transient, mu_l_fit_last(c));
  else if (!c.mu_l_from_gains.empty())
    std::snprintf(text, sizeof text, "note: mu_l = %.10g, fixed by the gains file %s (the configuration's fit agrees)",
                  c.plant.mu_l, c.mu_l_from_gains.c_str());
  else
    std::snprintf(text, sizeof text,
                  "note: mu_l = %.10g (fitted: the least-squares slope of v on x over the fault-free run, samples "
                  "%d..%d, noise seed %llu; --seed and --off do not fit again)",
                  c.plant.mu_l, c.transient, mu_l_fit_last(c), static_cast<unsigned long long>(c.noise_seed));
  return text;
}

Config load_config(const std::filesystem::path& path) { return parse_config(read_file(path), path); }

Config parse_config(const std::string& json_text, const std::filesystem::path& path) {
  const json root = parse(json_text, path.string());
  if (!root.is_object()) raise(path.string(), "the top level must be a JSON object");
  only_keys(root, "", {"$schema", "description", "sample_time", "samples", "transient", "noise_seed", "rms_window", "recovery", "plant", "inputs",
                       "disturbances", "faults", "scenarios", "observers", "design", "output_scales"});
  Config c;
  c.source = path;
  const std::filesystem::path base = path.parent_path();
  c.sample_time = number(root, "", "sample_time");
  check_sample_time(c.sample_time);
  c.samples = int(integer(require(root, "", "samples"), "samples", 1, 100000000));
  c.transient = int(integer_or(root, "transient", 0, 0, c.samples - 1));
  c.noise_seed = std::uint64_t(integer_or(root, "noise_seed", 0, 0, std::numeric_limits<long long>::max()));
  c.rms_window = int(integer_or(root, "rms_window", 1, 1, c.samples));
  c.recovery = int(integer_or(root, "recovery", 0, 0, c.samples));

  c.plant = plant(require(root, "", "plant"), "plant", &c.mu_l_fitted);
  const json& pj = root["plant"];
  const Eigen::Index n1 = c.plant.A11.rows(), n2 = c.plant.A22.rows(), n = n1 + n2;
  const Eigen::Index nu = c.plant.B11.cols(), p = c.plant.C2.rows();

  // Inputs: one entry per column of B11.
  const json& in = require(root, "", "inputs");
  c.inputs = signals(in, "inputs", base, c.samples);
  if (Eigen::Index(c.inputs.size()) != nu)
    raise("inputs", "has ", c.inputs.size(), " entries, B11 has ", nu, " columns");

  const json empty = json::array();
  c.disturbances = signals(optional(root, "disturbances") ? root["disturbances"] : empty, "disturbances", base, c.samples);
  const Eigen::Index q = Eigen::Index(c.disturbances.size());

  const json& fj = optional(root, "faults") ? root["faults"] : empty;
  if (!fj.is_array()) raise("faults", "must be an array of fault names");
  for (std::size_t i = 0; i < fj.size(); ++i) {
    if (!fj[i].is_string()) raise(index("faults", i), "must be a string");
    check_name(fj[i].get<std::string>(), index("faults", i));
    c.fault_names.push_back(fj[i].get<std::string>());
  }
  const Eigen::Index nf = Eigen::Index(c.fault_names.size());

  c.plant.dA = matrix_or_zero(pj, "plant", "dA", n, n);
  c.plant.dB = matrix_or_zero(pj, "plant", "dB", n, nu);
  c.plant.E = matrix_or_zero(pj, "plant", "E", n, q);
  c.plant.Dd = matrix_or_zero(pj, "plant", "Dd", p, q);
  c.plant.Bf = matrix_or_zero(pj, "plant", "Bf", n, nf);
  c.plant.Df = matrix_or_zero(pj, "plant", "Df", p, nf);
  c.output_scales = Eigen::VectorXd::Ones(p);
  if (const json* s = optional(root, "output_scales")) {
    if (!s->is_array() || Eigen::Index(s->size()) != p)
      raise("output_scales", "must be an array of ", p, " number(s), one per output (row of plant.C2)");
    for (Eigen::Index i = 0; i < p; ++i) {
      const double sigma = number((*s)[std::size_t(i)], index("output_scales", std::size_t(i)));
      if (!(sigma > 0)) raise(index("output_scales", std::size_t(i)), "must be > 0, got ", sigma);
      c.output_scales(i) = sigma;
    }
    // The model's output i is y_i / σ_i: its rows of C2, Dd and Df divided.
    for (Eigen::Index i = 0; i < p; ++i) {
      c.plant.C2.row(i) /= c.output_scales(i);
      c.plant.Dd.row(i) /= c.output_scales(i);
      c.plant.Df.row(i) /= c.output_scales(i);
    }
  }

  // Shapes, with the reason each is expected, before the library's own check.
  expect_shape(c.plant.A11, "plant.A11", n1, n1, "square");
  expect_shape(c.plant.B11, "plant.B11", n1, nu, "n1 x nu");
  expect_shape(c.plant.C1, "plant.C1", 1, n1, "1 x n1");
  expect_shape(c.plant.A22, "plant.A22", n2, n2, "square");
  expect_shape(c.plant.B22, "plant.B22", n2, 1, "n2 x 1");
  expect_shape(c.plant.C2, "plant.C2", p, n2, "p x n2");
  expect_shape(c.plant.dA, "plant.dA", n, n, "n x n");
  expect_shape(c.plant.dB, "plant.dB", n, nu, "n x nu");
  expect_shape(c.plant.E, "plant.E", n, q, "n x q, one column per disturbance");
  expect_shape(c.plant.Dd, "plant.Dd", p, q, "p x q, one column per disturbance");
  expect_shape(c.plant.Bf, "plant.Bf", n, nf, "n x nf, one column per fault");
  expect_shape(c.plant.Df, "plant.Df", p, nf, "p x nf, one column per fault");
  try {
    c.plant.validate();
  } catch (const Error& e) {
    throw e.within("plant");
  }
  if (c.mu_l_fitted) c.plant.mu_l = fitted_mu_l(c);

  const json& sj = require(root, "", "scenarios");
  if (!sj.is_array() || sj.empty()) raise("scenarios", "must be a non-empty array");
  std::set<std::string> names;
  for (std::size_t i = 0; i < sj.size(); ++i) {
    c.scenarios.push_back(scenario(sj[i], index("scenarios", i), c.fault_names, c.samples));
    if (!names.insert(c.scenarios.back().name).second)
      raise(join(index("scenarios", i), "name"), "duplicate name '", c.scenarios.back().name, "'");
    const Scenario& sc = c.scenarios.back();
    if (sc.onsets && onset_shifts(sc, c).empty())
      raise(join(index("scenarios", i), "onsets"), "no onset in [", (*sc.onsets)[0], ", ", (*sc.onsets)[1],
            "] keeps the whole fault pattern inside the run of ", c.samples, " samples",
            std::all_of(sc.faults.begin(), sc.faults.end(), [](const auto& f) { return f.empty(); }) ? " (the scenario has no fault)" : "");
    if (sc.onset_draw == Scenario::OnsetDraw::EachFault)
      for (std::size_t f = 0; f < sc.faults.size(); ++f)
        if (!sc.faults[f].empty() && channel_shifts(sc, f, c).empty())
          raise(join(index("scenarios", i), "onset_draw"), "the faults of '", c.fault_names[f],
                "' do not fit anywhere in the onset range of the run of ", c.samples, " samples");
  }

  const json& oj = require(root, "", "observers");
  if (!oj.is_array() || oj.empty()) raise("observers", "must be a non-empty array");
  names.clear();
  for (std::size_t i = 0; i < oj.size(); ++i) {
    const std::string where = index("observers", i);
    only_keys(oj[i], where, {"name", "description", "K1", "K1_frequencies", "K2", "K3", "K4", "L", "gains_file"});
    ObserverSpec o;
    o.name = name(oj[i], where, "name");
    if (!names.insert(o.name).second) raise(join(where, "name"), "duplicate name '", o.name, "'");
    if (const json* gf = optional(oj[i], "gains_file")) {
      if (!gf->is_string()) raise(join(where, "gains_file"), "must be a path");
      for (const char* k : {"K1", "K1_frequencies", "K2", "K3", "K4", "L"})
        if (optional(oj[i], k)) raise(join(where, k), "give gains_file or the gains, not both");
      std::filesystem::path file = gf->get<std::string>();
      if (file.is_relative()) file = base / file;
      o.gains = gains_for(c, file);
    } else {
      o.gains = gains_in_model_units(gains(oj[i], where, c.sample_time), c.output_scales);
    }
    check_gains(o.gains, where, n, p);
    c.observers.push_back(std::move(o));
  }
  c.design.disturbance_band = FrequencyBand::full(c.sample_time);
  if (const json* d = optional(root, "design")) c.design = design_section(*d, c.sample_time);
  return c;
}

json thresholds_json(const ThresholdsFile& f) {
  json j;
  j["sfd_thresholds"] = 1;
  j["plant_fingerprint"] = f.plant_fingerprint;
  j["sample_time"] = f.sample_time;
  j["rms_window"] = f.rms_window;
  j["transient"] = f.transient;
  j["rule"] = f.rule;
  j["logs"] = f.logs;
  j["observers"] = json::array();
  for (const auto& o : f.observers)
    j["observers"].push_back({{"name", o.observer},
                              {"gains_fingerprint", o.gains_fingerprint},
                              {"threshold", o.threshold},
                              {"evidence", o.evidence}});
  return j;
}

ThresholdsFile parse_thresholds_json(const std::string& text, const std::string& where) {
  const json j = parse(text, where);
  if (!j.is_object()) raise(where, "the top level must be a JSON object (a thresholds file of sfd-calibrate)");
  try {  // fields are named under the file: "FILE: observers[0].threshold: ..."
    only_keys(j, "", {"$schema", "description", "sfd_thresholds", "plant_fingerprint", "sample_time", "rms_window",
                      "transient", "rule", "logs", "observers"});
    integer(require(j, "", "sfd_thresholds"), "sfd_thresholds", 1, 1);
    ThresholdsFile f;
    f.plant_fingerprint = text_field(j, "", "plant_fingerprint");
    f.sample_time = number(j, "", "sample_time");
    f.rms_window = int(integer(require(j, "", "rms_window"), "rms_window", 1, 100000000));
    f.transient = int(integer(require(j, "", "transient"), "transient", 0, 100000000));
    if (const json* r = optional(j, "rule")) f.rule = *r;
    if (const json* l = optional(j, "logs")) f.logs = *l;
    const json& oj = require(j, "", "observers");
    if (!oj.is_array() || oj.empty()) raise("observers", "must be a non-empty array");
    for (std::size_t i = 0; i < oj.size(); ++i) {
      const std::string w = index("observers", i);
      only_keys(oj[i], w, {"name", "gains_fingerprint", "threshold", "evidence"});
      CalibratedThreshold t;
      t.observer = name(oj[i], w, "name");
      t.gains_fingerprint = text_field(oj[i], w, "gains_fingerprint");
      t.threshold = number(oj[i], w, "threshold");
      if (t.threshold < 0) raise(join(w, "threshold"), "must be >= 0, got ", t.threshold);
      if (const json* e = optional(oj[i], "evidence")) t.evidence = *e;
      f.observers.push_back(std::move(t));
    }
    return f;
  } catch (const Error& e) {
    throw Error(where + ": " + e.field(), e.message());
  }
}

std::vector<double> thresholds_from_file(const Config& c, const std::filesystem::path& path) {
  const std::string where = path.string();
  const ThresholdsFile f = parse_thresholds_json(read_file(path), where);
  if (f.plant_fingerprint != plant_fingerprint(c.plant, c.sample_time))
    raise((where + ": plant_fingerprint"), "the thresholds were calibrated for another plant model (", f.plant_fingerprint,
          "; this one is ", plant_fingerprint(c.plant, c.sample_time), ": its Al, B, C, output_scales, mu_l or sample_time differ)");
  if (f.sample_time != c.sample_time)
    raise((where + ": sample_time"), "is ", f.sample_time, ", the configuration's is ", c.sample_time);
  if (f.rms_window != c.rms_window)
    raise((where + ": rms_window"), "the thresholds are for the moving RMS over ", f.rms_window,
          " sample(s), this run evaluates ", c.rms_window, " (the configuration's rms_window, or --rms-window)");
  if (f.transient != c.transient)
    raise((where + ": transient"), "the thresholds were calibrated after a transient of ", f.transient,
          " samples, the configuration's is ", c.transient);
  std::vector<double> out;
  for (const auto& o : c.observers) {
    const auto it = std::find_if(f.observers.begin(), f.observers.end(),
                                 [&](const CalibratedThreshold& t) { return t.observer == o.name; });
    if (it == f.observers.end()) {
      std::string known;
      for (const auto& t : f.observers) known += (known.empty() ? "" : ", ") + t.observer;
      raise((where + ": observers"), "no threshold for observer '", o.name, "' (the file has: ", known,
            "): calibrate it with sfd-calibrate");
    }
    if (it->gains_fingerprint != gains_fingerprint(o.gains))
      raise((where + ": observers." + o.name), "calibrated for other gains (", it->gains_fingerprint, "; these are ",
            gains_fingerprint(o.gains), "): calibrate again for these gains");
    out.push_back(it->threshold);
  }
  return out;
}

}  // namespace sfd::app
