#include "rig/io/gnuplot.hpp"
#include "rig/io/text_file.hpp"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <utility>

#include "rig/io/float_format.hpp"

namespace imurig::io {
namespace {

namespace fs = std::filesystem;

// gnuplot single-quoted string: no escapes are processed, '' stands for one quote.
std::string quoted(const std::string& text) {
  std::string out = "'";
  for (char c : text) {
    if (c == '\'') out += '\'';
    out += c;
  }
  out += '\'';
  return out;
}

bool needs_bounds(PlotStyle style) {
  return style == PlotStyle::kErrorBars || style == PlotStyle::kBand;
}

void append_number(std::string& out, double v) {
  if (std::isfinite(v)) {
    append_shortest(out, v);
  } else {
    out += "NaN";
  }
}

std::string plot_clause(const PlotSeries& s, std::size_t index, const std::string& data_file) {
  std::string c = quoted(data_file) + " index " + std::to_string(index);
  const std::string lw = " lw " + format_shortest(s.line_width);
  const std::string color = s.color.empty() ? "" : " lc rgb " + quoted(s.color);
  const std::string dash = s.dashed ? " dt 2" : " dt 1";
  const std::string point =
      " pt " + std::to_string(s.point_type) + " ps " + format_shortest(s.point_size);
  switch (s.style) {
    case PlotStyle::kLines:
      c += " using 1:2 with lines" + lw + dash + color;
      break;
    case PlotStyle::kPoints:
      c += " using 1:2 with points" + point + color;
      break;
    case PlotStyle::kLinesPoints:
      c += " using 1:2 with linespoints" + lw + dash + point + color;
      break;
    case PlotStyle::kErrorBars:
      c += " using 1:2:3:4 with yerrorbars" + lw + point + color;
      break;
    case PlotStyle::kBand:
      c += " using 1:3:4 with filledcurves fs transparent solid " +
           format_shortest(s.band_opacity) + " noborder" + color;
      break;
  }
  c += s.title.empty() ? " notitle" : " title " + quoted(s.title) + " noenhanced";
  return c;
}

[[noreturn]] void fail(const std::string& message) {
  throw std::runtime_error(message);
}

}  // namespace

std::string gnuplot_program() {
  const char* env = std::getenv("IMURIG_GNUPLOT");
  return env != nullptr && *env != '\0' ? std::string(env) : std::string("gnuplot");
}

std::string plot_data(const PlotSpec& spec) {
  std::string out;
  for (std::size_t i = 0; i < spec.series.size(); ++i) {
    const PlotSeries& s = spec.series[i];
    const std::string name = "plot series " + std::to_string(i) + " ('" + s.title + "')";
    const bool band = s.style == PlotStyle::kBand;
    if (!band && s.y.size() != s.x.size()) {
      throw std::invalid_argument(name + ": x and y differ in length");
    }
    if (needs_bounds(s.style) &&
        (s.y_lower.size() != s.x.size() || s.y_upper.size() != s.x.size())) {
      throw std::invalid_argument(name + ": needs y_lower and y_upper as long as x");
    }
    if (i > 0) out += "\n\n";
    out += "# " + name + "\n";
    for (std::size_t k = 0; k < s.x.size(); ++k) {
      append_number(out, s.x[k]);
      out += ' ';
      append_number(out, band ? std::nan("") : s.y[k]);
      if (needs_bounds(s.style)) {
        out += ' ';
        append_number(out, s.y_lower[k]);
        out += ' ';
        append_number(out, s.y_upper[k]);
      }
      out += '\n';
    }
    if (s.x.empty()) out += "NaN NaN\n";  // an empty block would merge with the next
  }
  return out;
}

std::string plot_script(const PlotSpec& spec, const std::string& data_file,
                        const std::string& png_file, const std::string& svg_file) {
  const std::string size = std::to_string(spec.width_px) + "," + std::to_string(spec.height_px);
  const std::string font = "font 'Sans," + std::to_string(spec.font_pt) + "'";
  std::string s;
  s += "# written by imurig (rig/io/gnuplot.cpp); run `gnuplot " +
       fs::path(data_file).stem().string() + ".gp` in this directory to redraw\n";
  s += "set encoding utf8\n";
  s += "set terminal pngcairo size " + size + " " + font + " enhanced\n";
  s += "set output " + quoted(png_file) + "\n";
  // Text is literal (noenhanced: '_' and '^' in names stay as typed); only the log tics use
  // enhanced mode for their superscripts.
  if (!spec.title.empty()) s += "set title " + quoted(spec.title) + " noenhanced\n";
  if (!spec.x_label.empty()) s += "set xlabel " + quoted(spec.x_label) + " noenhanced\n";
  if (!spec.y_label.empty()) s += "set ylabel " + quoted(spec.y_label) + " noenhanced\n";
  if (spec.log_x) s += "set logscale x\nset format x '10^{%L}'\n";
  if (spec.log_y) s += "set logscale y\nset format y '10^{%L}'\n";
  if (spec.grid) s += "set grid xtics ytics mxtics mytics lc rgb '#dddddd'\n";
  if (spec.equal_aspect) s += "set size ratio -1\n";
  if (spec.x_range) {
    s += "set xrange [" + format_shortest(spec.x_range->first) + ":" +
         format_shortest(spec.x_range->second) + "]\n";
  }
  if (spec.y_range) {
    s += "set yrange [" + format_shortest(spec.y_range->first) + ":" +
         format_shortest(spec.y_range->second) + "]\n";
  }
  s += spec.key.empty() ? "unset key\n" : "set key " + spec.key + "\n";
  for (const std::string& line : spec.extra_commands) s += line + "\n";
  if (spec.series.empty()) throw std::invalid_argument("plot_script: the plot has no series");
  s += "plot ";
  for (std::size_t i = 0; i < spec.series.size(); ++i) {
    if (i > 0) s += ", \\\n     ";
    s += plot_clause(spec.series[i], i, data_file);
  }
  s += "\n";
  s += "set terminal svg size " + size + " " + font + " enhanced background '#ffffff'\n";
  s += "set output " + quoted(svg_file) + "\n";
  s += "replot\n";
  s += "unset output\n";
  return s;
}

namespace {

fs::path directory_of(const fs::path& p) {
  return p.has_parent_path() ? p.parent_path() : fs::path(".");
}

// Writes <out_stem>.dat and <out_stem>.gp; gnuplot is not run yet.
PlotFiles write_plot_files(const PlotSpec& spec, const fs::path& out_stem) {
  const fs::path dir = directory_of(out_stem);
  const std::string stem = out_stem.filename().string();
  if (stem.empty()) throw std::invalid_argument("render_plot: empty output stem");
  PlotFiles files{dir / (stem + ".dat"), dir / (stem + ".gp"), dir / (stem + ".png"),
                  dir / (stem + ".svg")};
  write_text_file(files.data, plot_data(spec));
  write_text_file(files.script, plot_script(spec, stem + ".dat", stem + ".png", stem + ".svg"));
  return files;
}

void check_images(const PlotFiles& files) {
  for (const fs::path& image : {files.png, files.svg}) {
    std::error_code ec;
    if (!fs::exists(image, ec) || fs::file_size(image, ec) == 0) {
      fail("gnuplot ran " + files.script.string() + " but did not write " + image.string());
    }
  }
}

// gnuplot `cd` argument leading from `from` to `to` (both directories), and the way back.
std::pair<std::string, std::string> relative_dirs(const fs::path& from, const fs::path& to) {
  const fs::path there =
      fs::absolute(to).lexically_normal().lexically_relative(fs::absolute(from).lexically_normal());
  if (there.empty()) fail("cannot reach " + to.string() + " from " + from.string());
  std::string back;
  for (const fs::path& part : there) {
    if (part == ".") continue;
    if (part == "..") fail("batch figure " + to.string() + " lies outside " + from.string());
    back += back.empty() ? ".." : "/..";
  }
  return {there.generic_string(), back.empty() ? "." : back};
}

}  // namespace

PlotFiles render_plot(const PlotSpec& spec, const fs::path& out_stem) {
  const PlotFiles files = write_plot_files(spec, out_stem);
  run_gnuplot(files.script.filename(), directory_of(out_stem));
  check_images(files);
  return files;
}

std::string batch_script_text(const std::vector<PlotJob>& jobs, const fs::path& batch_script) {
  const fs::path home = directory_of(batch_script);
  std::string s =
      "# written by imurig (rig/io/gnuplot.cpp): every figure of this report in one gnuplot run;\n"
      "# run `gnuplot " +
      batch_script.filename().string() + "` in this directory to redraw them all\n";
  for (const PlotJob& job : jobs) {
    const auto [there, back] = relative_dirs(home, directory_of(job.out_stem));
    s += "cd " + quoted(there) + "\n";
    s += "load " + quoted(job.out_stem.filename().string() + ".gp") + "\n";
    s += "cd " + quoted(back) + "\n";
    s += "reset\n";
  }
  return s;
}

std::vector<PlotFiles> render_plots(const std::vector<PlotJob>& jobs,
                                    const fs::path& batch_script) {
  std::vector<PlotFiles> files;
  files.reserve(jobs.size());
  for (const PlotJob& job : jobs) files.push_back(write_plot_files(job.spec, job.out_stem));
  if (jobs.empty()) return files;
  write_text_file(batch_script, batch_script_text(jobs, batch_script));
  run_gnuplot(batch_script.filename(), directory_of(batch_script));
  for (const PlotFiles& f : files) check_images(f);
  return files;
}

void run_gnuplot(const fs::path& script_file, const fs::path& working_dir) {
  const std::string program = gnuplot_program();
  int err_pipe[2];   // gnuplot's stderr
  int exec_pipe[2];  // errno of a failed exec (close-on-exec: EOF on success)
  // Close-on-exec (dup2 onto stderr clears it in the child): a gnuplot started by another thread
  // at the same time must not inherit this pipe, or our read would wait for it to exit too.
  if (::pipe2(err_pipe, O_CLOEXEC) != 0)
    fail("cannot start gnuplot: pipe: " + std::string(std::strerror(errno)));
  if (::pipe2(exec_pipe, O_CLOEXEC) != 0) {
    ::close(err_pipe[0]);
    ::close(err_pipe[1]);
    fail("cannot start gnuplot: pipe: " + std::string(std::strerror(errno)));
  }
  const std::string dir = working_dir.string();
  const std::string script = script_file.string();
  const pid_t pid = ::fork();
  if (pid < 0) {
    const int e = errno;
    for (int fd : {err_pipe[0], err_pipe[1], exec_pipe[0], exec_pipe[1]}) ::close(fd);
    fail("cannot start gnuplot: fork: " + std::string(std::strerror(e)));
  }
  if (pid == 0) {
    // Child: only async-signal-safe calls until exec.
    ::close(err_pipe[0]);
    ::close(exec_pipe[0]);
    ::dup2(err_pipe[1], STDERR_FILENO);
    const int null = ::open("/dev/null", O_RDWR);
    if (null >= 0) {
      ::dup2(null, STDIN_FILENO);
      ::dup2(null, STDOUT_FILENO);
    }
    int e = 0;
    if (::chdir(dir.c_str()) != 0) {
      e = errno;
    } else {
      char* const argv[] = {const_cast<char*>(program.c_str()), const_cast<char*>(script.c_str()),
                            nullptr};
      ::execvp(program.c_str(), argv);
      e = errno;
    }
    [[maybe_unused]] const ssize_t w = ::write(exec_pipe[1], &e, sizeof e);
    ::_exit(127);
  }
  ::close(err_pipe[1]);
  ::close(exec_pipe[1]);
  int exec_errno = 0;
  const ssize_t got = ::read(exec_pipe[0], &exec_errno, sizeof exec_errno);
  ::close(exec_pipe[0]);
  std::string errors;
  char buffer[4096];
  for (;;) {
    const ssize_t n = ::read(err_pipe[0], buffer, sizeof buffer);
    if (n > 0) {
      if (errors.size() < 16384) errors.append(buffer, static_cast<std::size_t>(n));
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    break;
  }
  ::close(err_pipe[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (got == static_cast<ssize_t>(sizeof exec_errno)) {
    if (exec_errno == ENOENT) {
      fail("gnuplot not found: cannot run '" + program +
           "' (install gnuplot with the pngcairo and svg terminals, e.g. `apt-get install "
           "gnuplot-nox`, or point IMURIG_GNUPLOT at it)");
    }
    fail("cannot run '" + program + "' in " + dir + ": " + std::strerror(exec_errno));
  }
  while (!errors.empty() && (errors.back() == '\n' || errors.back() == '\r')) errors.pop_back();
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    fail("gnuplot failed on " + (working_dir / script_file).string() +
         (WIFEXITED(status) ? " (exit status " + std::to_string(WEXITSTATUS(status)) + ")"
                            : " (killed by a signal)") +
         (errors.empty() ? std::string() : ":\n" + errors));
  }
}

}  // namespace imurig::io
