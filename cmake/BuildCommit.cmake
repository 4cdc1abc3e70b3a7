# Writes OUTPUT (a C++ file defining imurig::detail::kBuildCommit) with the git commit of
# SOURCE_DIR, "+dirty" when tracked files differ from it, or "" when SOURCE_DIR is not a git
# checkout (a source tarball). Run at every build (cmake/Version.cmake); the file is rewritten only
# when its text changes, so an unchanged commit recompiles nothing.
set(commit "")
find_package(Git QUIET)
if(GIT_FOUND)
  execute_process(COMMAND ${GIT_EXECUTABLE} -C ${SOURCE_DIR} rev-parse --short=12 HEAD
    OUTPUT_VARIABLE commit OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    set(commit "")
  else()
    execute_process(COMMAND ${GIT_EXECUTABLE} -C ${SOURCE_DIR} diff-index --quiet HEAD --
      RESULT_VARIABLE dirty ERROR_QUIET)
    if(NOT dirty EQUAL 0)
      string(APPEND commit "+dirty")
    endif()
  endif()
endif()
set(text "// Generated at build time by cmake/BuildCommit.cmake. Do not edit.
namespace imurig::detail {
extern const char* const kBuildCommit;
const char* const kBuildCommit = \"${commit}\";
}  // namespace imurig::detail
")
set(old "")
if(EXISTS ${OUTPUT})
  file(READ ${OUTPUT} old)
endif()
if(NOT old STREQUAL text)
  file(WRITE ${OUTPUT} "${text}")
endif()
