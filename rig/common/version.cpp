#include "rig/common/version.hpp"

#include "imurig/version_config.hpp"

namespace imurig {
namespace detail {
extern const char* const kBuildCommit;  // generated at build time (cmake/BuildCommit.cmake)
}  // namespace detail

std::string_view version() {
  return IMURIG_VERSION;
}

std::string_view git_commit() {
  return detail::kBuildCommit;
}

std::string_view compiler() {
  return IMURIG_COMPILER;
}

std::string program_version() {
  std::string text = "imurig ";
  text += version();
  if (!git_commit().empty()) {
    text += " (";
    text += git_commit();
    text += ')';
  }
  return text;
}

std::string version_report() {
  std::string text = program_version();
  text += "\ncompiler: ";
  text += compiler();
  const std::string_view build_type = IMURIG_BUILD_TYPE;
  if (!build_type.empty()) {
    text += "\nbuild type: ";
    text += build_type;
  }
  return text;
}

}  // namespace imurig
