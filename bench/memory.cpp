// Memory of the long jobs (issue targets: under 200 MB each): a 10^7-sample
// simulation streamed to a CSV, and a Monte Carlo of 10^5 runs. Each reports
// the process's peak resident set (getrusage), which only grows, so the second
// figure bounds both jobs.
#include <sys/resource.h>

#include <filesystem>

#include <benchmark/benchmark.h>

#include "sfd_app/config.hpp"
#include "sfd_app/monte_carlo.hpp"
#include "sfd_app/simulation.hpp"

namespace {

double peak_rss_mb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_maxrss) / 1024.0;  // kB on Linux
}

sfd::app::Config paper() {
  return sfd::app::load_config(std::filesystem::path(SFD_SOURCE_DIR) / "examples" / "paper.json");
}

void BM_Simulate1e7Samples(benchmark::State& state) {
  auto c = paper();
  c.samples = 10000000;
  const auto csv = std::filesystem::temp_directory_path() / "sfd_bench_long.csv";
  for (auto _ : state) benchmark::DoNotOptimize(sfd::app::simulate_to_file(c, c.scenarios[0], 1, 5, csv, false).observers);
  std::filesystem::remove(csv);
  state.counters["peak_rss_MB"] = peak_rss_mb();
}
BENCHMARK(BM_Simulate1e7Samples)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

void BM_MonteCarlo1e5Runs(benchmark::State& state) {
  auto c = paper();
  c.samples = 700;  // the first fault event (400..600) and its aftermath: 10^5 runs in under a minute
  for (auto& channel : c.scenarios[0].faults) {
    std::vector<sfd::app::FaultSegment> kept;
    for (const auto& s : channel)
      if (s.to < c.samples) kept.push_back(s);
    channel = kept;
  }
  sfd::app::MonteCarloOptions o;
  for (std::uint64_t s = 1; s <= 100000; ++s) o.seeds.push_back(s);
  for (auto _ : state) benchmark::DoNotOptimize(sfd::app::monte_carlo(c, c.scenarios[0], o).front().missed.mean);
  state.counters["peak_rss_MB"] = peak_rss_mb();
}
BENCHMARK(BM_MonteCarlo1e5Runs)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
