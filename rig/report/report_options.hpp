// Options shared by the run and the campaign report (`rig report`).
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace imurig::report {

/// Which rendering the page's <img> elements show; both are always written.
enum class ImageFormat { kPng, kSvg };

/// "png" or "svg"; throws std::invalid_argument naming the value otherwise.
ImageFormat parse_image_format(std::string_view text);
std::string_view extension(ImageFormat format);  // "png", "svg"

struct ReportOptions {
  ImageFormat format = ImageFormat::kSvg;
  std::vector<std::string> estimators;  // empty: every estimator stored
  unsigned threads = 0;                 // workers recomputing estimates; 0: one per core
};

/// What a report wrote: the page and every file of every figure.
struct ReportOutput {
  std::filesystem::path index;
  std::vector<std::filesystem::path> pages;  // index first, then run pages
  std::vector<std::filesystem::path> files;  // .dat, .gp, .png, .svg of every figure
  std::filesystem::path figure_script;       // figures.gp: every figure in one gnuplot run
};

}  // namespace imurig::report
