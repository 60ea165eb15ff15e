// sfd-discretize: sample a continuous-time block x' = A x + B u with a
// zero-order hold and print the discrete A, B as JSON (docs/tutorial.md).

#include <cstdio>
#include <exception>
#include <string>

#include "sfd/discretize.hpp"
#include "sfd/error.hpp"
#include "sfd_app/arguments.hpp"
#include "sfd_app/config.hpp"
#include "sfd_app/csv.hpp"
#include "sfd_app/output_file.hpp"
#include "sfd_app/records.hpp"
#include "sfd_app/summary.hpp"

using sfd::app::ExitCode;
using sfd::app::status;

namespace {

/// Rows as JSON arrays, 12 significant digits (the sampling is exact to rounding;
/// 12 digits keep a pasted matrix within 1e-12 of it).
std::string rows(const sfd::MatrixXd& M, const char* indent) {
  std::string s = "[";
  for (Eigen::Index r = 0; r < M.rows(); ++r) {
    s += r ? std::string(",\n") + indent + " [" : "[";
    for (Eigen::Index c = 0; c < M.cols(); ++c) {
      char v[32];
      std::snprintf(v, sizeof v, "%s%.12g", c ? ", " : "", M(r, c));
      s += v;
    }
    s += "]";
  }
  return s + "]";
}

}  // namespace

int main(int argc, char** argv) {
  sfd::app::DiscretizeArguments a;
  const auto parsed = sfd::app::parse_discretize_arguments(argc, argv, a);
  if (!parsed.run()) {
    std::fputs(parsed.message.c_str(), parsed.exit_code == 0 ? stdout : stderr);
    return parsed.exit_code;
  }
  sfd::app::install_cleanup_handlers();
  try {
    const auto block = sfd::app::load_continuous_block(a.input);
    const auto d = sfd::zero_order_hold(block.A, block.B, a.sample_time);
    char T[32];
    std::snprintf(T, sizeof T, "%.12g", a.sample_time);
    const std::string text = std::string("{\n  \"sample_time\": ") + T + ",\n  \"A\": " + rows(d.A, "      ") +
                             ",\n  \"B\": " + rows(d.B, "      ") + "\n}\n";
    if (a.summary_json == "-") sfd::app::keep_stdout_for_data();
    for (const auto& output : {a.output, a.summary_json})
      if (!output.empty()) sfd::app::check_not_input(output, a.input, "the output");
    sfd::app::OutputSet outputs;  // the result and its summary together, or neither
    outputs.write(a.output.empty() ? "-" : a.output, text);
    if (!a.summary_json.empty()) {
      auto j = sfd::app::summary_head("sfd-discretize");
      j.update({{"input", a.input},
                {"states", d.A.rows()},
                {"inputs", d.B.cols()},
                {"sample_time", a.sample_time},
                {"A", sfd::app::rows(d.A)},
                {"B", sfd::app::rows(d.B)}});
      outputs.write(a.summary_json, j.dump(2) + "\n");
    }
    outputs.commit();
    return status(ExitCode::Done);
  } catch (const sfd::Error& e) {
    std::fputs(sfd::app::error_line("sfd-discretize", e.what()).c_str(), stderr);
    return status(ExitCode::BadInput);
  } catch (const std::exception& e) {
    std::fputs(sfd::app::error_line("sfd-discretize", e.what()).c_str(), stderr);
    return status(ExitCode::Unexpected);
  }
}
