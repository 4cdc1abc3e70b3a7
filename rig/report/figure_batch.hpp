// The figures of one report, queued while the pages are written and rendered at the end by ONE
// gnuplot process (io::render_plots): starting gnuplot with its cairo terminals costs about as
// much as drawing a figure, so a report of twenty figures pays it once instead of twenty times.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "rig/io/gnuplot.hpp"
#include "rig/report/report_options.hpp"

namespace imurig::report {

class FigureBatch {
 public:
  /// Figures go below `report_dir`; the batch script is report_dir/figures.gp.
  FigureBatch(std::filesystem::path report_dir, const ReportOptions& options);

  /// Queues `spec` for report_dir/<sub>/<stem>.{dat,gp,png,svg} (sub created) and returns the
  /// figure's HTML: the image in the chosen format, its caption and links to the other format,
  /// the data and the script.
  std::string figure(io::PlotSpec spec, const std::string& sub, const std::string& stem,
                     const std::string& caption);

  /// Renders every queued figure in one gnuplot run and adds their files to `out` (the batch
  /// script as out.figure_script), in queue order. Throws std::runtime_error when gnuplot fails.
  void render_all(ReportOutput& out);

  std::size_t queued() const { return jobs_.size(); }

 private:
  std::filesystem::path dir_;
  const ReportOptions& options_;
  std::vector<io::PlotJob> jobs_;
};

}  // namespace imurig::report
