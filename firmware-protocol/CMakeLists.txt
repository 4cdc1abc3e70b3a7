# imurig_firmware_protocol: code shared by the host and the module firmware. It must compile
# freestanding for the Due's Cortex-M3: no exceptions, no RTTI, no heap (see check_cortex_m3.sh).
# Every .cpp below firmware-protocol/ except the Arduino sketch adapter (built only by the Arduino IDE).
file(GLOB_RECURSE IMURIG_FW_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER IMURIG_FW_SOURCES EXCLUDE REGEX "/arduino/")
add_library(imurig_firmware_protocol STATIC ${IMURIG_FW_SOURCES})
add_library(imurig::firmware_protocol ALIAS imurig_firmware_protocol)
set_target_properties(imurig_firmware_protocol PROPERTIES EXPORT_NAME firmware_protocol)
target_include_directories(imurig_firmware_protocol PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/imurig>)
target_link_libraries(imurig_firmware_protocol PRIVATE $<BUILD_INTERFACE:imurig_warnings>)

# The Cortex-M3 compile check (issue 4): compiles this library freestanding with
# arm-none-eabi-g++ (-mcpu=cortex-m3 -mthumb -fno-exceptions -fno-rtti -Os) and reports its code
# and static RAM size. Not part of `all`: run `cmake --build <dir> --target check_cortex_m3`
# (scripts/test.sh runs the script directly, so CI needs no configured build for it).
find_program(IMURIG_ARM_CXX arm-none-eabi-g++)
if(IMURIG_ARM_CXX)
  add_custom_target(check_cortex_m3
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_cortex_m3.sh
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    COMMENT "Compiling firmware-protocol/ for the Cortex-M3 (Arduino Due)"
    USES_TERMINAL)
endif()
