// Report generation benchmark: `rig report RUN` for one stored run, the
// pipeline fixture's 120 s record (40 s rest, 2 revolutions at 90 °/s, recorded by the simulated
// module and downloaded by the real client), analysed with every estimator in both init modes.
//  - BM_RunReport/stored:0 — per-sample estimates not stored: the report decodes the recording
//    and recomputes them (analyse_recording with keep_estimates), then renders 23 figures
//    (PNG + SVG each, all in one gnuplot run) and the page;
//  - BM_RunReport/stored:1 — estimates stored with the analyses (load_estimates), same figures.
// Wall time per report (ms); counters: figures = figures rendered, child_cpu_s = CPU time (user +
// system) of the child processes per report, i.e. of the one gnuplot run, which the wall time
// of a loaded machine hides.
#include <benchmark/benchmark.h>

#include <sys/resource.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "db/store.hpp"
#include "rig/analysis/stored_run.hpp"
#include "rig/report/run_report.hpp"
#include "tests/rig/analysis/stored_run_fixture.hpp"

namespace {

namespace analysis = imurig::analysis;
namespace db = imurig::db;
namespace fs = std::filesystem;
namespace report = imurig::report;

double children_cpu_s() {
  rusage u{};
  ::getrusage(RUSAGE_CHILDREN, &u);
  auto seconds = [](const timeval& t) {
    return static_cast<double>(t.tv_sec) + static_cast<double>(t.tv_usec) * 1e-6;
  };
  return seconds(u.ru_utime) + seconds(u.ru_stime);
}

void BM_RunReport(benchmark::State& state) {
  const bool stored = state.range(0) != 0;
  const fs::path dir =
      fs::temp_directory_path() /
      ("imurig_bench_report_" + std::to_string(::getpid()) + "_" + std::to_string(state.range(0)));
  fs::remove_all(dir);
  fs::create_directories(dir);
  double figures = 0.0;
  {
    db::Store store(dir / "rig.db");
    const auto run = analysis::testing::store_simulated(
        store, analysis::testing::turning_recording(), "rate-90", db::RunKind::kRotation, 90.0, 2.0,
        analysis::testing::kTurningRecordS);
    analysis::StoredRunOptions options;
    options.store_estimates = stored;
    analysis::analyse_stored_run(store, run.run, options);
    const db::RunRecord record = *store.run(run.run);
    const double cpu_before_s = children_cpu_s();
    for (auto _ : state) {
      const report::ReportOutput out =
          report::write_run_report(store, record, dir / "out", report::ReportOptions{});
      figures = static_cast<double>(out.files.size() / 4);
      benchmark::DoNotOptimize(out.index);
    }
    state.counters["child_cpu_s"] =
        (children_cpu_s() - cpu_before_s) / static_cast<double>(state.iterations());
  }
  state.counters["figures"] = figures;
  fs::remove_all(dir);
}
BENCHMARK(BM_RunReport)
    ->ArgName("stored")
    ->Arg(0)
    ->Arg(1)
    ->Iterations(3)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
