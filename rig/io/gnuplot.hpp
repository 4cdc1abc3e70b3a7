// A small gnuplot runner shared by every command that draws (rig allan, rig calibrate, reports):
// a plot is described as data (PlotSpec), written to <stem>.dat and <stem>.gp, and rendered by
// the installed gnuplot to <stem>.png (pngcairo) and <stem>.svg. The data and the script stay
// next to the images, so a user can edit and re-run the script.
//
// gnuplot is found as $IMURIG_GNUPLOT when set, else `gnuplot` on PATH. A missing gnuplot or a
// failing script is a std::runtime_error that says so (with gnuplot's own message).
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace imurig::io {

enum class PlotStyle {
  kLines,
  kPoints,
  kLinesPoints,
  kErrorBars,  // points with vertical bars from y_lower to y_upper
  kBand,       // translucent band between y_lower and y_upper (y unused)
};

struct PlotSeries {
  std::string title;  // legend entry; empty: not in the legend
  std::vector<double> x;
  std::vector<double> y;
  std::vector<double> y_lower;  // kErrorBars and kBand
  std::vector<double> y_upper;
  PlotStyle style = PlotStyle::kLines;
  std::string color;  // "#rrggbb"; empty: gnuplot's default sequence
  double line_width = 1.5;
  bool dashed = false;
  int point_type = 7;  // gnuplot pt (7: filled circle)
  double point_size = 0.6;
  double band_opacity = 0.2;
};

struct PlotSpec {
  std::string title;
  std::string x_label;
  std::string y_label;
  bool log_x = false;
  bool log_y = false;
  bool equal_aspect = false;  // one unit is as long on x as on y (a circle stays round)
  std::optional<std::pair<double, double>> x_range;
  std::optional<std::pair<double, double>> y_range;
  std::string key = "top right";  // gnuplot `set key` argument; empty: no legend
  bool grid = true;
  int width_px = 900;
  int height_px = 650;
  int font_pt = 10;  // of every text of the figure (title, labels, tics, legend)
  std::vector<PlotSeries> series;
  std::vector<std::string> extra_commands;  // raw gnuplot lines, run just before `plot`
};

struct PlotFiles {
  std::filesystem::path data;
  std::filesystem::path script;
  std::filesystem::path png;
  std::filesystem::path svg;
};

/// The data file of `spec`: one block per series (x y [y_lower y_upper]), blocks separated by
/// two blank lines (gnuplot's `index`), numbers in shortest round-trip form, non-finite values
/// as NaN (gnuplot leaves them out). Throws std::invalid_argument for a series whose columns
/// differ in length or that lacks the bounds its style needs.
std::string plot_data(const PlotSpec& spec);

/// The gnuplot script of `spec` reading `data_file` and writing `png_file` then `svg_file`
/// (file names as gnuplot will see them, relative to its working directory).
std::string plot_script(const PlotSpec& spec, const std::string& data_file,
                        const std::string& png_file, const std::string& svg_file);

/// Writes <out_stem>.dat and <out_stem>.gp and runs gnuplot in out_stem's directory to make
/// <out_stem>.png and <out_stem>.svg. Throws std::runtime_error naming the file or gnuplot's
/// error; creates no directories (the caller does).
PlotFiles render_plot(const PlotSpec& spec, const std::filesystem::path& out_stem);

/// One figure of a batch: its spec and where its files go (<out_stem>.{dat,gp,png,svg}).
struct PlotJob {
  PlotSpec spec;
  std::filesystem::path out_stem;
};

/// The script that renders a batch: for each job, `cd` into its directory (relative to the
/// directory of `batch_script`), `load` its own .gp, come back and `reset`.
std::string batch_script_text(const std::vector<PlotJob>& jobs,
                              const std::filesystem::path& batch_script);

/// Every job's .dat and .gp as render_plot writes them, then `batch_script` (batch_script_text),
/// and ONE gnuplot run on it in batch_script's directory: a report with twenty figures pays
/// gnuplot's start-up (≈ 0.15 s with the cairo terminals) once. The per-figure scripts stay
/// standalone. Throws like render_plot; gnuplot stops at the first failing figure and its
/// message names that figure's script and line.
std::vector<PlotFiles> render_plots(const std::vector<PlotJob>& jobs,
                                    const std::filesystem::path& batch_script);

/// Runs gnuplot on `script_file` with `working_dir` as its current directory. Throws
/// std::runtime_error when gnuplot cannot be started (not installed) or exits with an error,
/// quoting what it printed on stderr.
void run_gnuplot(const std::filesystem::path& script_file,
                 const std::filesystem::path& working_dir);

/// The program run_gnuplot starts: $IMURIG_GNUPLOT, or "gnuplot".
std::string gnuplot_program();

}  // namespace imurig::io
