// The report of one run (`rig report RUN`): the run's metadata, calibration and metrics tables
// (estimators × init modes: the paper's Table 5 columns and ours) and the paper's figures for it,
// rendered by gnuplot: yaw and pitch against the truth (Figs. 6 and 9), gyro-bias estimates
// (Figs. 8 and 10), container-frame acceleration (Fig. 7), the magnetometer circle before and
// after the hard-iron removal (Fig. 4); a static run shows its Allan deviation with the fitted
// terms (Figs. 2–3) instead. docs/report.md describes the page.
#pragma once

#include <filesystem>
#include <string>

#include "db/store.hpp"
#include "rig/report/figure_batch.hpp"
#include "rig/report/report_options.hpp"

namespace imurig::report {

/// Directory name of a run's figures inside the report directory: "run-<run_number>".
std::string run_figure_dir(const db::RunRecord& run);

/// Writes the run's page `dir/page_name` and queues its figures (under dir/run-<N>/) in
/// `figures`, which the caller renders (FigureBatch::render_all) once every page is written.
/// `back_link` (relative href, may be empty) is shown as a link at the top. Throws
/// std::runtime_error when a file cannot be written.
void write_run_page(db::Store& store, const db::RunRecord& run, const std::filesystem::path& dir,
                    const std::string& page_name, const std::string& back_link,
                    const ReportOptions& options, FigureBatch& figures, ReportOutput& out);

/// The report of one run: dir/index.html and dir/run-<N>/ (dir created if needed), every
/// figure rendered by one gnuplot run. Throws std::runtime_error when gnuplot fails.
ReportOutput write_run_report(db::Store& store, const db::RunRecord& run,
                              const std::filesystem::path& dir, const ReportOptions& options);

}  // namespace imurig::report
