# imurig_firmware_protocol: code shared by the host and the module firmware. It must compile
# freestanding for the Due's Cortex-M3: no exceptions, no RTTI, no heap (see check_cortex_m3.sh).
file(GLOB IMURIG_FW_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(imurig_firmware_protocol STATIC ${IMURIG_FW_SOURCES})
target_include_directories(imurig_firmware_protocol PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(imurig_firmware_protocol PRIVATE imurig_warnings)
