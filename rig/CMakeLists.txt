# imurig_rig: transport, device drivers, simulators, analysis pipeline, and the `rig` command line.
# Every .cpp below rig/ except the command line (rig/cli/) is part of the library.
file(GLOB_RECURSE IMURIG_RIG_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER IMURIG_RIG_SOURCES EXCLUDE REGEX "/rig/cli/")
add_library(imurig_rig STATIC ${IMURIG_RIG_SOURCES})
target_include_directories(imurig_rig PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(imurig_rig PUBLIC imurig_estimators imurig_firmware_protocol
  imurig_sequences imurig_db
  nlohmann_json::nlohmann_json fmt::fmt yaml-cpp Boost::boost Threads::Threads
  PkgConfig::libserialport PRIVATE imurig_warnings)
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
