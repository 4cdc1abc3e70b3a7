#include "rig/report/report_options.hpp"

#include <stdexcept>
#include <string>

namespace imurig::report {

ImageFormat parse_image_format(std::string_view text) {
  if (text == "png") return ImageFormat::kPng;
  if (text == "svg") return ImageFormat::kSvg;
  throw std::invalid_argument("--format '" + std::string(text) + "': expected png or svg");
}

std::string_view extension(ImageFormat format) {
  return format == ImageFormat::kPng ? "png" : "svg";
}

}  // namespace imurig::report
