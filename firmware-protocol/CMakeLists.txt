# imurig_firmware_protocol: code shared by the host and the module firmware. It must compile
# freestanding for the Due's Cortex-M3: no exceptions, no RTTI, no heap (see check_cortex_m3.sh).
# Every .cpp below firmware-protocol/ except the Arduino sketch adapter (built only by the Arduino IDE).
file(GLOB_RECURSE IMURIG_FW_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER IMURIG_FW_SOURCES EXCLUDE REGEX "/arduino/")
add_library(imurig_firmware_protocol STATIC ${IMURIG_FW_SOURCES})
target_include_directories(imurig_firmware_protocol PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(imurig_firmware_protocol PRIVATE imurig_warnings)
