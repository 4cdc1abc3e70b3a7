// The gnuplot runner: data and script files, rendered PNG and SVG, and clear errors when gnuplot
// is missing or fails.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>

#include "rig/io/gnuplot.hpp"

namespace imurig::io {
namespace {

namespace fs = std::filesystem;

fs::path temp_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / (name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

PlotSpec sample_plot() {
  PlotSpec spec;
  spec.title = "it's a test: σ(τ) with_underscores";
  spec.x_label = "tau [s]";
  spec.y_label = "sigma";
  spec.log_x = true;
  spec.log_y = true;
  PlotSeries band;
  band.style = PlotStyle::kBand;
  PlotSeries points;
  points.title = "gx";
  points.style = PlotStyle::kErrorBars;
  points.color = "#d62728";
  PlotSeries line;
  line.title = "fit";
  line.dashed = true;
  for (int i = 1; i <= 20; ++i) {
    const double x = 0.01 * i * i;
    const double y = 1.0 / std::sqrt(x);
    for (PlotSeries* s : {&band, &points, &line}) {
      s->x.push_back(x);
      s->y.push_back(y);
      s->y_lower.push_back(0.9 * y);
      s->y_upper.push_back(1.1 * y);
    }
  }
  line.y_lower.clear();
  line.y_upper.clear();
  spec.series = {band, points, line};
  return spec;
}

class ScopedEnv {
 public:
  ScopedEnv(const char* name, const char* value) : name_(name) {
    const char* old = std::getenv(name);
    had_ = old != nullptr;
    if (had_) old_ = old;
    ::setenv(name, value, 1);
  }
  ~ScopedEnv() {
    if (had_) {
      ::setenv(name_, old_.c_str(), 1);
    } else {
      ::unsetenv(name_);
    }
  }

 private:
  const char* name_;
  bool had_ = false;
  std::string old_;
};

TEST(Gnuplot, RendersPngAndSvg) {
  const fs::path dir = temp_dir("gnuplot_ok");
  const PlotFiles files = render_plot(sample_plot(), dir / "allan_gyro");
  EXPECT_GT(fs::file_size(files.png), 1000u);
  EXPECT_GT(fs::file_size(files.svg), 1000u);
  std::ifstream png(files.png, std::ios::binary);
  char magic[4] = {};
  png.read(magic, 4);
  EXPECT_EQ(std::string(magic + 1, 3), "PNG");
  std::ifstream svg(files.svg);
  const std::string text((std::istreambuf_iterator<char>(svg)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("<svg"), std::string::npos);
  EXPECT_TRUE(fs::exists(files.data));
  EXPECT_TRUE(fs::exists(files.script));
  fs::remove_all(dir);
}

TEST(Gnuplot, DataBlocksAndQuoting) {
  const PlotSpec spec = sample_plot();
  const std::string data = plot_data(spec);
  EXPECT_NE(data.find("\n\n\n# plot series 1"), std::string::npos);
  const std::string script = plot_script(spec, "d.dat", "p.png", "p.svg");
  EXPECT_NE(script.find("'it''s a test"), std::string::npos);  // gnuplot's quote escape
  EXPECT_NE(script.find("index 2"), std::string::npos);
  EXPECT_NE(script.find("set terminal pngcairo"), std::string::npos);
  EXPECT_NE(script.find("set terminal svg"), std::string::npos);
  PlotSpec bad = spec;
  bad.series[1].y_upper.pop_back();
  EXPECT_THROW(plot_data(bad), std::invalid_argument);
}

TEST(Gnuplot, MissingGnuplotIsAClearError) {
  const ScopedEnv env("IMURIG_GNUPLOT", "/nonexistent/gnuplot");
  const fs::path dir = temp_dir("gnuplot_missing");
  try {
    render_plot(sample_plot(), dir / "plot");
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("gnuplot not found"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

TEST(Gnuplot, FailingScriptQuotesGnuplot) {
  const fs::path dir = temp_dir("gnuplot_fail");
  {
    std::ofstream out(dir / "broken.gp");
    out << "plot sin(x) with nonsense\n";
  }
  try {
    run_gnuplot("broken.gp", dir);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("gnuplot failed"), std::string::npos) << what;
    EXPECT_NE(what.find("broken.gp"), std::string::npos) << what;
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace imurig::io
