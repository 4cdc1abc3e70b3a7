# The project's version has one source, project(VERSION) in CMakeLists.txt. This writes it (and
# the compiler) into a generated header, and the git commit into a generated source at every
# build, for rig/common/version.hpp.
set(IMURIG_GENERATED_DIR ${PROJECT_BINARY_DIR}/generated)
configure_file(${PROJECT_SOURCE_DIR}/cmake/version_config.hpp.in
  ${IMURIG_GENERATED_DIR}/imurig/version_config.hpp @ONLY)
set(IMURIG_BUILD_COMMIT_SOURCE ${IMURIG_GENERATED_DIR}/imurig/build_commit.cpp)
add_custom_target(imurig_build_commit
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
    -DOUTPUT=${IMURIG_BUILD_COMMIT_SOURCE} -P ${PROJECT_SOURCE_DIR}/cmake/BuildCommit.cmake
  BYPRODUCTS ${IMURIG_BUILD_COMMIT_SOURCE}
  VERBATIM)
