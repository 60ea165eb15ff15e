#include "sfd_app/recorded.hpp"

#include <cmath>
#include <cstdio>

#include "sfd/error_dynamics.hpp"
#include "sfd/evaluation.hpp"
#include "sfd/observer.hpp"
#include "sfd/stability.hpp"
#include "sfd_app/csv.hpp"
#include "sfd_app/plots.hpp"
#include "sfd_app/streaming_evaluation.hpp"

namespace sfd::app {

RecordedSummary run_recorded(const Config& c, LineSource& in, const std::string& source, OutputFile& residuals,
                             const RecordedOptions& o) {
  LogReader log(c, in, source, o);
  StreamingEvaluationOptions eo;
  eo.thresholds = o.thresholds;
  eo.fault_channels = o.fault_columns.size();
  eo.transient = o.transient;
  eo.rms_window = o.rms_window;
  eo.recovery = o.recovery;
  eo.sample_time = c.sample_time;
  eo.consecutive = o.consecutive;
  StreamingEvaluation evaluation(c, eo);

  CsvRowWriter out(residuals.stream());
  out.text("k");
  if (log.timed()) out.text("t");
  for (const auto& name : residual_columns(c)) out.text(name);
  for (const auto& name : alarm_columns(c)) out.text(name);
  out.end_row();

  std::size_t k = 0;
  while (log.next()) {
    const auto bad = evaluation.add(log.t(), log.u(), log.y(), log.active());
    if (bad)
      detail::raise(log.where(), "observer '", c.observers[*bad].name, "': the residual is not finite (rho(A~) = ",
                    evaluation.evaluations()[*bad].spectral_radius, ")");
    out.index(k);
    if (log.timed()) out.number(log.t());
    for (std::size_t i = 0; i < c.observers.size(); ++i) {
      const auto& r = evaluation.residual(i);
      for (Eigen::Index j = 0; j < r.size(); ++j) out.number(r(j));
    }
    write_alarm_cells(out, evaluation, c.observers.size());
    out.end_row();
    ++k;
  }
  if (k <= o.transient)  // no sample to judge: a figure of none would read as a clean bill
    detail::raise(source, "has ", k, " data row(s), none after the transient of ", o.transient,
                  " samples: nothing to evaluate (give a longer log, or a shorter \"transient\" in the configuration)");
  RecordedSummary sum;
  sum.rows = k;
  sum.observers = evaluation.evaluations();
  sum.plot = evaluation.figure("Residuals, recorded " + source);
  return sum;
}

RecordedSummary run_recorded(const Config& c, std::istream& in, const std::string& source, OutputFile& residuals,
                             const RecordedOptions& o) {
  StreamLines lines(in, source);
  return run_recorded(c, lines, source, residuals, o);
}

RecordedSummary run_recorded(const Config& c, const std::filesystem::path& input, OutputFile& residuals,
                             const RecordedOptions& o) {
  check_not_input(residuals.target(), input, "--recorded-out");
  FdLines lines(input);
  return run_recorded(c, lines, lines.source(), residuals, o);
}

RecordedSummary run_recorded(const Config& c, const std::filesystem::path& input, const std::filesystem::path& output,
                             const RecordedOptions& o) {
  check_not_input(output, input, "--recorded-out");
  OutputFile out(output);
  RecordedSummary sum = run_recorded(c, input, out, o);
  out.commit();
  return sum;
}

}  // namespace sfd::app
