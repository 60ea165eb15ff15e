// Throughput of the recorded-data mode: a CSV of 10^6 measured samples read,
// run through both observers of the paper configuration and written back,
// streaming (memory does not grow with the file).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <vector>

#include <benchmark/benchmark.h>

#include "sfd_app/config.hpp"
#include "sfd_app/recorded.hpp"

namespace {

double worst(const std::vector<double>& v) { return *std::max_element(v.begin(), v.end()); }

void BM_RecordedCsv(benchmark::State& state) {
  const auto config = sfd::app::load_config(std::filesystem::path(SFD_SOURCE_DIR) / "examples" / "paper.json");
  const auto dir = std::filesystem::temp_directory_path() / "sfd_bench_recorded";
  std::filesystem::create_directories(dir);
  const long rows = state.range(0);
  {
    std::FILE* f = std::fopen((dir / "in.csv").string().c_str(), "w");
    std::fprintf(f, "t,u,y\n");
    for (long k = 0; k < rows; ++k)
      std::fprintf(f, "%.17g,%.17g,%.17g\n", 0.01 * double(k), 6 * std::sin(0.06 * double(k)), std::sin(0.02 * double(k)));
    std::fclose(f);
  }
  sfd::app::RecordedOptions o;
  o.time_column = "t";
  o.thresholds = {0.025, 0.025};
  o.transient = 200;
  for (auto _ : state) benchmark::DoNotOptimize(sfd::app::run_recorded(config, dir / "in.csv", dir / "out.csv", o).rows);
  state.SetItemsProcessed(state.iterations() * rows);
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_RecordedCsv)->Arg(1000000)->Unit(benchmark::kMillisecond)->ComputeStatistics("max", worst);

}  // namespace

BENCHMARK_MAIN();
