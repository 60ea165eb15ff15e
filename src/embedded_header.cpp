#include "sfd_app/embedded_header.hpp"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <limits>
#include <set>
#include <sstream>

#include "sfd/error.hpp"
#include "sfd/plant.hpp"
#include "sfd/stability.hpp"
#include "sfd/error_dynamics.hpp"
#include "sfd/free_directions.hpp"

namespace sfd::app {
namespace {

/// A name a header may declare: letters, digits and '_', not starting with a
/// digit, not a C++ keyword, not reserved to the implementation ("__", "_X").
bool is_identifier(const std::string& s) {
  if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_')) return false;
  for (char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) return false;
  if (s.find("__") != std::string::npos || (s[0] == '_' && s.size() > 1 && std::isupper(static_cast<unsigned char>(s[1]))))
    return false;
  static const std::set<std::string> keywords = {
      "alignas", "alignof", "and", "and_eq", "asm", "auto", "bitand", "bitor", "bool", "break", "case", "catch",
      "char", "char8_t", "char16_t", "char32_t", "class", "compl", "concept", "const", "consteval", "constexpr",
      "constinit", "const_cast", "continue", "co_await", "co_return", "co_yield", "decltype", "default", "delete",
      "do", "double", "dynamic_cast", "else", "enum", "explicit", "export", "extern", "false", "float", "for",
      "friend", "goto", "if", "inline", "int", "long", "mutable", "namespace", "new", "noexcept", "not", "not_eq",
      "nullptr", "operator", "or", "or_eq", "private", "protected", "public", "register", "reinterpret_cast",
      "requires", "return", "short", "signed", "sizeof", "static", "static_assert", "static_cast", "struct",
      "switch", "template", "this", "thread_local", "throw", "true", "try", "typedef", "typeid", "typename",
      "union", "unsigned", "using", "virtual", "void", "volatile", "wchar_t", "while", "xor", "xor_eq", "std"};
  return keywords.count(s) == 0;
}

/// Text safe inside a // comment: control bytes (a newline would end the
/// comment and start code) become '?', and a trailing backslash, which would
/// splice the next line into the comment, is followed by a '.'.
std::string comment_text(const std::string& s) {
  std::string out;
  for (char c : s) out += (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) ? '?' : c;
  if (!out.empty() && out.back() == '\\') out += '.';
  return out;
}

/// `name` as a row-major std::array, each entry rounded once to the target type.
void write_array(std::ostream& os, const char* name, const MatrixXd& M, const char* rows, const char* cols,
                 bool single) {
  os << "inline constexpr std::array<Scalar, " << rows << " * " << cols << "> " << name << " = {";
  for (Eigen::Index i = 0; i < M.rows() && M.cols() > 0; ++i) {
    os << "\n    ";
    for (Eigen::Index j = 0; j < M.cols(); ++j) {
      if (single && !std::isfinite(static_cast<float>(M(i, j))))
        detail::raise(name, "entry (", i, ",", j, ") = ", M(i, j), " does not fit in float (use --double)");
      os << (j ? " " : "") << cpp_literal(M(i, j), single) << ",";
    }
  }
  os << (M.size() ? "\n};\n" : "};\n");
}

/// The model's free directions when the header's rounded Al keeps them exactly
/// (Al V = V to the last bit, computed in double on the rounded entries: products of
/// floats are exact there); else none, and `note` says why (docs/method.md §4.8).
FreeDirections exact_free_directions(const MatrixXd& Al, bool single, std::string& note) {
  FreeDirections f = free_directions(Al);
  if (f.count() == 0) return f;
  const auto rounded = [single](const MatrixXd& M) -> MatrixXd {
    return single ? M.cast<float>().cast<double>().eval() : M;
  };
  const MatrixXd A = rounded(Al), V = rounded(f.V);
  const double mismatch = (A * V - V).cwiseAbs().maxCoeff();
  if (mismatch > 1e-14 * V.cwiseAbs().maxCoeff()) {
    std::ostringstream why;
    why << "Al has " << f.count() << " free direction(s) (a pole at z = 1), but its " << (single ? "float" : "double")
        << " entries do not keep them exactly (|Al V - V| = " << mismatch
        << "), so the header does not re-centre: the residual's rounding grows with |y| (docs/method.md 4.8)";
    note = why.str();
    f.V.resize(Al.rows(), 0);
    f.W.resize(0, Al.rows());
  }
  return f;
}

}  // namespace

std::string cpp_literal(double x, bool single) {
  char buf[40];
  if (single) std::snprintf(buf, sizeof buf, "%.9g", static_cast<double>(static_cast<float>(x)));
  else std::snprintf(buf, sizeof buf, "%.17g", x);
  std::string literal = buf;
  if (literal.find_first_of(".e") == std::string::npos) literal += ".0";  // 1 -> 1.0 (and 1.0f)
  return single ? literal + "f" : literal;
}

EmbeddedHeader embedded_observer_header(const Plant& plant, double sample_time, const DynamicGains& gains,
                                        const EmbeddedHeaderOptions& options) {
  if (!is_identifier(options.name_space))
    detail::raise("namespace", "'", comment_text(options.name_space),
                  "' is not a usable C++ identifier (letters, digits, '_'; no keyword, no '__')");
  const auto model = nominal_model(plant);
  gains.validate(model.Al.rows(), model.C.rows());
  const double rho = spectral_radius(error_dynamics(model, gains).A);
  EmbeddedHeader header;
  const FreeDirections free = exact_free_directions(model.Al, options.single_precision, header.note);
  header.free_directions = free.count();

  std::ostringstream os;
  os << "// Generated by sfd (sfd-embed / sfd-design --header). Do not edit: regenerate.\n";
  if (!options.origin.empty()) os << "// " << comment_text(options.origin) << "\n";
  os << "//\n"
        "// The dynamic robust observer of Zhou & Tan (2015) (docs/method.md §2), row-major arrays:\n"
        "//   r(k) = y(k) - C xh(k);  z(k+1) = K1 z + K2 r;  xh(k+1) = Al xh + B u + K3 z + K4 r\n"
        "// Al, B, C: the base-zone model (the nonlinearity replaced by its gain mu_l).\n"
        "// V, W: the model's free directions (Al V = V, W V = I: a pole at z = 1, such as a motor's\n"
        "// angle); with free_directions > 0 run it as sfd::RecentredObserver, whose rounding does\n"
        "// not grow with |y| (docs/method.md 4.8). sfd::RecentredObserver with none is sfd::Observer.\n";
  if (has_output_scales(options.output_scales))
    os << "// y: each measured output divided by output_scale (below).\n";
  char rho_text[40];
  std::snprintf(rho_text, sizeof rho_text, "%.6f", rho);
  os << "// rho(A~) = " << rho_text << " (double precision, on the plant's nominal model).\n"
     << "#pragma once\n\n#include <array>\n\nnamespace " << options.name_space << " {\n\n"
     << "using Scalar = " << (options.single_precision ? "float" : "double") << ";\n"
     << "inline constexpr int n = " << model.Al.rows() << ";   // states\n"
     << "inline constexpr int nu = " << model.B.cols() << ";  // inputs\n"
     << "inline constexpr int p = " << model.C.rows() << ";   // outputs\n"
     << "inline constexpr int m = " << gains.K1.rows() << ";   // observer states (0: conventional)\n"
     << "inline constexpr int free_directions = " << free.count() << ";  // drifting states re-centred\n";
  char T[40];
  std::snprintf(T, sizeof T, "%.17g", sample_time);
  os << "inline constexpr double sample_time = " << T << ";  // [s]\n\n";
  const bool s = options.single_precision;
  write_array(os, "Al", model.Al, "n", "n", s);
  write_array(os, "B", model.B, "n", "nu", s);
  write_array(os, "C", model.C, "p", "n", s);
  write_array(os, "K1", gains.K1, "m", "m", s);
  write_array(os, "K2", gains.K2, "m", "p", s);
  write_array(os, "K3", gains.K3, "n", "m", s);
  write_array(os, "K4", gains.K4, "n", "p", s);
  write_array(os, "V", free.V, "n", "free_directions", s);
  write_array(os, "W", free.W, "free_directions", "n", s);
  if (has_output_scales(options.output_scales)) {
    if (options.output_scales.size() != model.C.rows())
      detail::raise("output_scales", options.output_scales.size(), " scale(s) for ", model.C.rows(), " output(s)");
    os << "// The model's outputs are the measured ones divided by these (the configuration's\n"
          "// output_scales): give step() y[i] / output_scale[i]; r is then in those units.\n";
    write_array(os, "output_scale", options.output_scales.transpose(), "1", "p", s);
  }
  os << "\n}  // namespace " << options.name_space << "\n";
  if (!strictly_stable(rho))
    detail::raise("observer", "rho(A~) = ", rho, " on this plant: the observer's error diverges, so it is not "
                  "exported to firmware (were the gains designed for another plant?)");
  header.text = os.str();
  return header;
}

}  // namespace sfd::app
