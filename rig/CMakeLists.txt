# imurig_rig: transport, device drivers, simulators, analysis pipeline, and the `rig` command line.
# Every .cpp below rig/ except the command line (rig/cli/) is part of the library.
file(GLOB_RECURSE IMURIG_RIG_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER IMURIG_RIG_SOURCES EXCLUDE REGEX "/rig/cli/")
add_library(imurig_rig STATIC ${IMURIG_RIG_SOURCES})
add_library(imurig::rig ALIAS imurig_rig)
# The git commit, rewritten at build time only when it changes (cmake/Version.cmake); kept out of
# the unity batches so a new commit recompiles one small file.
target_sources(imurig_rig PRIVATE ${IMURIG_BUILD_COMMIT_SOURCE})
set_source_files_properties(${IMURIG_BUILD_COMMIT_SOURCE} PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON
  GENERATED ON)
add_dependencies(imurig_rig imurig_build_commit)
target_include_directories(imurig_rig PRIVATE ${IMURIG_GENERATED_DIR})
set_target_properties(imurig_rig PROPERTIES EXPORT_NAME rig)
target_include_directories(imurig_rig PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/imurig>)
target_link_libraries(imurig_rig PUBLIC imurig_estimators imurig_firmware_protocol
  imurig_sequences imurig_db
  nlohmann_json::nlohmann_json fmt::fmt yaml-cpp Boost::boost Threads::Threads
  PkgConfig::libserialport PRIVATE $<BUILD_INTERFACE:imurig_warnings>)
# Asio: no deprecated interfaces; std::error_code-compatible errors.
# BOOST_ASIO_DISABLE_TIMERFD: the epoll reactor then waits with epoll's own timeout instead of
# re-arming a timerfd on every timer change, one system call less per timer (simulated runs arm
# thousands per second of rig time).
target_compile_definitions(imurig_rig PUBLIC BOOST_ASIO_NO_DEPRECATED BOOST_ASIO_DISABLE_TIMERFD)

file(GLOB_RECURSE IMURIG_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_executable(rig ${IMURIG_CLI_SOURCES})
target_link_libraries(rig PRIVATE imurig_rig CLI11::CLI11 imurig_warnings)

# The QEMU module (rig/sim/qemu/) finds the image the build made; `rig` is built after it.
if(IMURIG_QEMU_IMAGE_ELF)
  target_compile_definitions(imurig_rig PRIVATE IMURIG_DEFAULT_QEMU_IMAGE="${IMURIG_QEMU_IMAGE_ELF}")
  add_dependencies(rig qemu_mps2_image)
endif()
