// Monte Carlo of the paper example: 1000 runs × 2000 samples with both
// observers (fault type 1), on all cores and on one.
#include <filesystem>
#include <thread>

#include <benchmark/benchmark.h>

#include "sfd_app/config.hpp"
#include "sfd_app/monte_carlo.hpp"

namespace {

void BM_MonteCarlo1000(benchmark::State& state) {
  const auto c = sfd::app::load_config(std::filesystem::path(SFD_SOURCE_DIR) / "examples" / "paper.json");
  sfd::app::MonteCarloOptions o;
  for (std::uint64_t s = 1; s <= 1000; ++s) o.seeds.push_back(s);
  o.threads = unsigned(state.range(0));
  state.SetLabel(std::to_string(o.threads ? o.threads : std::thread::hardware_concurrency()) + " thread(s)");
  for (auto _ : state) benchmark::DoNotOptimize(sfd::app::monte_carlo(c, c.scenarios[0], o).front().missed.mean);
}
BENCHMARK(BM_MonteCarlo1000)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
