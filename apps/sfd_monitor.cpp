// sfd-monitor: watch a live log. Every observer runs on CSV rows as they
// arrive; each alarm event (started, confirmed, cleared) is one JSON line on
// standard output, flushed at once, so that a pipe or a broker client passes
// it on. Memory does not grow with the run.

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

#include "sfd/alarm_events.hpp"
#include "sfd/error.hpp"
#include "sfd_app/arguments.hpp"
#include "sfd_app/calibration.hpp"
#include "sfd_app/config.hpp"
#include "sfd_app/event_text.hpp"
#include "sfd_app/line_source.hpp"
#include "sfd_app/log_reader.hpp"
#include "sfd_app/streaming_evaluation.hpp"

using sfd::app::ExitCode;
using sfd::app::status;

namespace {

std::atomic<bool> stop_requested{false};
std::atomic<int> stop_signal{0};

extern "C" void request_stop(int sig) {
  stop_signal = sig;
  stop_requested = true;
}

/// SIGTERM, SIGINT and SIGHUP end the run after the row in hand; installed
/// without SA_RESTART, so that a read waiting for the next row returns at once.
/// SIGPIPE is ignored: a closed standard output is a write error, reported.
void install_stop_handlers() {
  struct sigaction sa {};
  sa.sa_handler = request_stop;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;
  for (int sig : {SIGTERM, SIGINT, SIGHUP}) sigaction(sig, &sa, nullptr);
  signal(SIGPIPE, SIG_IGN);
}

/// One JSON line on standard output in one write, so that a pipe passes it on
/// at once; throws sfd::Error if it cannot be written.
void emit(std::string& line) {
  line += '\n';
  for (std::size_t done = 0; done < line.size();) {
    const ssize_t n = ::write(STDOUT_FILENO, line.data() + done, line.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) throw sfd::Error("standard output", std::string("cannot write the event (") + std::strerror(errno) + ")");
    done += std::size_t(n);
  }
}

struct Watched {
  std::string head, threshold;  // `{"observer":"NAME","k":` and `,"threshold":T` (names are plain: check_name)
  double start_t = 0;
  std::size_t start_k = 0;
};

}  // namespace

int main(int argc, char** argv) {
  sfd::app::MonitorArguments a;
  const auto parsed = sfd::app::parse_monitor_arguments(argc, argv, a);
  if (!parsed.run()) {
    std::fputs(parsed.message.c_str(), parsed.exit_code == 0 ? stdout : stderr);
    return parsed.exit_code;
  }
  install_stop_handlers();
  std::size_t rows = 0, bad = 0;
  try {
    for (const auto& [name, file] : a.observers) sfd::app::check_not_input(file, a.config, "--observer");
    auto config = sfd::app::load_config(a.config);
    if (a.rms_window) config.rms_window = *a.rms_window;
    for (const auto& [name, file] : a.observers) sfd::app::add_observer_from_file(config, name, file);
    if (const auto note = sfd::app::mu_l_note(config); !note.empty()) std::fprintf(stderr, "sfd-monitor: %s\n", note.c_str());
    const auto thresholds = sfd::app::log_thresholds(config, a.thresholds_file, a.threshold, a.scenario,
                                                     a.seed.value_or(config.noise_seed));

    sfd::app::StreamingEvaluationOptions eo;
    eo.thresholds = thresholds.values;
    eo.transient = std::size_t(config.transient);
    eo.rms_window = config.rms_window;
    eo.sample_time = config.sample_time;
    eo.consecutive = a.consecutive;
    eo.clear_after = a.clear_after;
    eo.plot = false;
    sfd::app::StreamingEvaluation evaluation(config, eo);
    std::vector<Watched> watched;
    for (std::size_t i = 0; i < config.observers.size(); ++i) {
      Watched w{"{\"observer\":\"" + config.observers[i].name + "\",\"k\":", ",\"threshold\":"};
      sfd::app::append_shortest(w.threshold, thresholds.values[i]);
      watched.push_back(std::move(w));
    }
    std::string line;  // the event being written; its capacity is kept from row to row

    sfd::app::FdLines lines(a.input, a.follow, &stop_requested);
    lines.on_rotation([](const std::string& note) {
      std::fprintf(stderr, "sfd-monitor: %s\n", note.c_str());
      std::fflush(stderr);
    });
    std::fprintf(stderr, "sfd-monitor: watching %s with %zu observer(s); thresholds: %s; %s events\n",
                 lines.source().c_str(), config.observers.size(), thresholds.source.c_str(),
                 a.events == "all" ? "all" : "confirmed");
    std::fflush(stderr);
    std::unique_ptr<sfd::app::LogReader> log;
    try {
      log = std::make_unique<sfd::app::LogReader>(config, lines, lines.source(), sfd::app::log_columns(a));
    } catch (const sfd::Error&) {
      if (stop_requested) return status(ExitCode::Done);  // stopped before the header came
      throw;
    }
    const bool all = a.events == "all";
    constexpr std::size_t shown_bad = 20;
    while (!stop_requested) {
      try {
        if (!log->next()) break;
      } catch (const sfd::Error& e) {
        if (a.bad_rows == "stop") throw;
        if (++bad <= shown_bad)
          std::fprintf(stderr, "sfd-monitor: skipped a row: %s%s\n", e.what(),
                       bad == shown_bad ? " (further bad rows are counted, not shown)" : "");
        continue;
      }
      if (const auto diverged = evaluation.add(log->t(), log->u(), log->y(), log->active()))
        throw sfd::Error(log->where(), "observer '" + config.observers[*diverged].name + "': the residual is not finite");
      const std::size_t k = rows++;
      for (std::size_t i = 0; i < watched.size(); ++i) {
        const unsigned change = evaluation.change(i);
        if (change == sfd::AlarmEventTracker::None) continue;
        auto& w = watched[i];
        const auto& ev = evaluation.events(i);
        auto start = [&] {  // the fields every event line begins with
          line.assign(w.head);
          sfd::app::append_integer(line, k);
          line += ",\"t\":";
          sfd::app::append_12g(line, log->t());
          line += ",\"statistic\":";
          sfd::app::append_shortest(line, evaluation.statistic(i));
          line += w.threshold;
        };
        auto since = [&] {
          line += ",\"start_k\":";
          sfd::app::append_integer(line, w.start_k);
          line += ",\"start_t\":";
          sfd::app::append_12g(line, w.start_t);
        };
        if (change & sfd::AlarmEventTracker::Started) {
          w.start_k = k, w.start_t = log->t();
          if (all) {
            start();
            line += ",\"event\":\"started\"}";
            emit(line);
          }
        }
        if (change & sfd::AlarmEventTracker::Confirmed) {
          start();
          line += ",\"event\":\"confirmed\"";
          since();
          line += '}';
          emit(line);
        }
        if ((change & sfd::AlarmEventTracker::Cleared) && (all || ev.confirmed())) {
          start();
          line += ",\"event\":\"cleared\"";
          since();
          line += ev.confirmed() ? ",\"confirmed\":true,\"alarms\":" : ",\"confirmed\":false,\"alarms\":";
          sfd::app::append_integer(line, ev.alarms());
          line += ",\"peak\":";
          sfd::app::append_shortest(line, ev.peak());
          line += '}';
          emit(line);
        }
      }
    }
    std::string open;
    for (std::size_t i = 0; i < watched.size(); ++i)
      if (evaluation.events(i).open())
        open += (open.empty() ? "" : ", ") + config.observers[i].name + (evaluation.events(i).confirmed() ? " (confirmed)" : "");
    const int sig = stop_signal.load();
    std::fprintf(stderr, "sfd-monitor: %s after %zu row(s), %zu bad row(s) skipped; alarm events open at the end: %s\n",
                 sig == SIGTERM ? "stopped by SIGTERM" : sig == SIGINT ? "stopped by SIGINT"
                                                      : sig == SIGHUP  ? "stopped by SIGHUP"
                                                                       : "end of the log",
                 rows, bad, open.empty() ? "none" : open.c_str());
    return status(ExitCode::Done);
  } catch (const sfd::Error& e) {
    std::fflush(stdout);
    std::fputs(sfd::app::error_line("sfd-monitor", std::string(e.what()) + " (after " + std::to_string(rows) +
                                                       " row(s), " + std::to_string(bad) + " skipped)")
                   .c_str(),
               stderr);
    return status(ExitCode::BadInput);
  } catch (const std::exception& e) {
    std::fputs(sfd::app::error_line("sfd-monitor", e.what()).c_str(), stderr);
    return status(ExitCode::Unexpected);
  }
}
