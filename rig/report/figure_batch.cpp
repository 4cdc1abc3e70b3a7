#include "rig/report/figure_batch.hpp"

#include <utility>

#include "rig/report/html.hpp"

namespace imurig::report {
namespace fs = std::filesystem;

FigureBatch::FigureBatch(fs::path report_dir, const ReportOptions& options)
    : dir_(std::move(report_dir)), options_(options) {}

std::string FigureBatch::figure(io::PlotSpec spec, const std::string& sub, const std::string& stem,
                                const std::string& caption) {
  fs::create_directories(dir_ / sub);
  jobs_.push_back({std::move(spec), dir_ / sub / stem});
  const bool png = options_.format == ImageFormat::kPng;
  const std::string base = sub + "/" + stem;
  const std::string src = base + "." + std::string(extension(options_.format));
  const std::string links = "<a href=\"" + html_escape(base + (png ? ".svg" : ".png")) + "\">" +
                            (png ? "SVG" : "PNG") + "</a> · <a href=\"" +
                            html_escape(base + ".dat") + "\">data</a> · <a href=\"" +
                            html_escape(base + ".gp") + "\">gnuplot script</a>";
  return html_figure(src, caption, links);
}

void FigureBatch::render_all(ReportOutput& out) {
  if (jobs_.empty()) return;
  const fs::path script = dir_ / "figures.gp";
  for (const io::PlotFiles& f : io::render_plots(jobs_, script)) {
    out.files.insert(out.files.end(), {f.data, f.script, f.png, f.svg});
  }
  out.figure_script = script;
  jobs_.clear();
}

}  // namespace imurig::report
