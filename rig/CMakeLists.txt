# imurig_rig: simulators, analysis pipeline and the `rig` command line.
file(GLOB IMURIG_RIG_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/sim/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/analysis/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/io/*.cpp)
add_library(imurig_rig STATIC ${IMURIG_RIG_SOURCES})
target_include_directories(imurig_rig PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(imurig_rig PUBLIC imurig_estimators imurig_firmware_protocol
  nlohmann_json::nlohmann_json fmt::fmt PRIVATE imurig_warnings)

file(GLOB IMURIG_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_executable(rig ${IMURIG_CLI_SOURCES})
target_link_libraries(rig PRIVATE imurig_rig CLI11::CLI11 imurig_warnings)
