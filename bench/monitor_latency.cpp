// sfd-monitor's latency at 1 kHz, from outside as a data source sees it: rows
// written one at a time on a 1 ms schedule, every 100th a spike that starts an
// alarm event; the time from writing that row to reading the "started" line it
// causes. One thread, no interpreter: what is measured is two pipes and the monitor.
// With /bin/cat in place of the monitor it measures the two pipes alone (the rows
// come back as they went), the floor this machine sets.
//   monitor_latency SFD_MONITOR CONFIG [ROWS]     monitor_latency /bin/cat - [ROWS]
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

namespace {

double now() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

void sleep_until(double t) {
  timespec ts{};
  ts.tv_sec = time_t(t);
  ts.tv_nsec = long((t - double(ts.tv_sec)) * 1e9);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) != 0) {
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: monitor_latency SFD_MONITOR CONFIG [ROWS]\n");
    return 2;
  }
  const long rows = argc > 3 ? std::atol(argv[3]) : 30000;
  const bool relay = std::string(argv[2]) == "-";  // the pipes alone: rows come back unchanged
  int in[2], out[2];
  if (pipe(in) != 0 || pipe(out) != 0) return 1;
  const pid_t child = fork();
  if (child == 0) {
    dup2(in[0], 0);
    dup2(out[1], 1);
    close(in[1]);
    close(out[0]);
    if (relay) execl(argv[1], argv[1], static_cast<char*>(nullptr));
    execl(argv[1], argv[1], argv[2], "--threshold", "0.5", "--consecutive", "1", "--clear-after", "1",
          static_cast<char*>(nullptr));
    _exit(127);
  }
  close(in[0]);
  close(out[1]);
  signal(SIGPIPE, SIG_IGN);
  const std::string header = "u,y\n";
  if (write(in[1], header.data(), header.size()) < 0) return 1;
  std::vector<double> latencies;
  std::string pending;
  char buf[65536];
  const double start = now() + 0.2;
  long missed = 0;
  for (long k = 0; k < rows; ++k) {
    const bool spike = k >= 1000 && k % 100 == 0;
    const std::string row = spike ? "0,5\n" : "0,0\n";
    sleep_until(start + 1e-3 * double(k));
    const double t0 = now();
    if (write(in[1], row.data(), row.size()) < 0) return 1;
    if (!spike) continue;
    const std::string want = "\"k\":" + std::to_string(k) + ",";
    bool found = false;
    while (!found) {  // read until the started line of row k (other lines are dropped)
      pollfd p{out[0], POLLIN, 0};
      if (poll(&p, 1, 100) <= 0) break;
      const ssize_t got = read(out[0], buf, sizeof buf);
      if (got <= 0) break;
      const double t1 = now();
      pending.append(buf, std::size_t(got));
      for (std::size_t nl; (nl = pending.find('\n')) != std::string::npos; pending.erase(0, nl + 1)) {
        const std::string line = pending.substr(0, nl);
        const bool seen = relay ? line == "0,5" : line.find(want) != std::string::npos &&
                                                      line.find("\"started\"") != std::string::npos;
        if (!found && seen) {
          latencies.push_back(t1 - t0);
          found = true;
        }
      }
    }
    missed += !found;
  }
  close(in[1]);
  while (read(out[0], buf, sizeof buf) > 0) {
  }
  int status = 0;
  waitpid(child, &status, 0);
  if (latencies.empty()) {
    std::fprintf(stderr, "no alarm event seen\n");
    return 1;
  }
  std::sort(latencies.begin(), latencies.end());
  auto at = [&](double q) { return 1e6 * latencies[std::size_t(q * double(latencies.size() - 1))]; };
  std::printf("%s latency at 1 kHz, %zu alarm starts (%ld spikes without one): p50 %.0f us, p99 %.0f us, "
              "max %.0f us\n",
              relay ? "two pipes alone (cat)" : "monitor", latencies.size(), missed, at(0.5), at(0.99), 1e6 * latencies.back());
  return at(0.99) <= 100 ? 0 : 3;
}
