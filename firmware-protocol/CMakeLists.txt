# imurig_firmware_protocol: code shared by the host and the module firmware. It must compile
# freestanding for the Due's Cortex-M3: no exceptions, no RTTI, no heap (see check_cortex_m3.sh).
# Every .cpp below firmware-protocol/ except the board code (the Arduino sketch adapter, built
# only by the Arduino IDE, and the QEMU image's board code, built by arm-none-eabi-gcc below).
file(GLOB_RECURSE IMURIG_FW_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER IMURIG_FW_SOURCES EXCLUDE REGEX "/(arduino|qemu-mps2)/")
add_library(imurig_firmware_protocol STATIC ${IMURIG_FW_SOURCES})
add_library(imurig::firmware_protocol ALIAS imurig_firmware_protocol)
set_target_properties(imurig_firmware_protocol PROPERTIES EXPORT_NAME firmware_protocol)
target_include_directories(imurig_firmware_protocol PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/imurig>)
target_link_libraries(imurig_firmware_protocol PRIVATE $<BUILD_INTERFACE:imurig_warnings>)

# The Cortex-M3 compile check (docs/module-hardware.md, "Compiling for the Cortex-M3"): compiles
# this library freestanding with arm-none-eabi-g++ (-mcpu=cortex-m3 -mthumb -fno-exceptions
# -fno-rtti -Os) and reports its code and static RAM size. Not part of `all`: run `cmake --build
# <dir> --target check_cortex_m3` (scripts/test.sh runs the script directly, so CI needs no
# configured build for it).
find_program(IMURIG_ARM_CXX arm-none-eabi-g++)
if(IMURIG_ARM_CXX)
  add_custom_target(check_cortex_m3
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_cortex_m3.sh
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    COMMENT "Compiling firmware-protocol/ for the Cortex-M3 (Arduino Due)"
    USES_TERMINAL)
endif()

# The firmware image for QEMU's mps2-an385 (docs/firmware.md, "The QEMU image"): a separate
# CMake project with the arm-none-eabi toolchain, part of `all` when IMURIG_QEMU_IMAGE is on (the
# dev preset) and arm-none-eabi-g++ is installed. Its build prints the image's flash and RAM use
# and fails above the budget. IMURIG_QEMU_IMAGE_ELF is where the image lands (the rig's default
# for `--module qemu`, and the QEMU test's image).
option(IMURIG_QEMU_IMAGE "Build the QEMU mps2-an385 firmware image (needs arm-none-eabi-gcc)" OFF)
set(IMURIG_QEMU_IMAGE_ELF "" CACHE INTERNAL "")
if(IMURIG_QEMU_IMAGE AND NOT IMURIG_ARM_CXX)
  message(WARNING "IMURIG_QEMU_IMAGE: arm-none-eabi-g++ not found, the QEMU image is not built "
                  "(and its test fails): apt-get install gcc-arm-none-eabi libnewlib-arm-none-eabi "
                  "(scripts/setup.sh does)")
elseif(IMURIG_QEMU_IMAGE)
  include(ExternalProject)
  set(image_dir ${CMAKE_CURRENT_BINARY_DIR}/qemu-mps2)
  ExternalProject_Add(qemu_mps2_image
    SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/qemu-mps2
    BINARY_DIR ${image_dir}
    CMAKE_ARGS -G Ninja
               -DCMAKE_TOOLCHAIN_FILE=${CMAKE_CURRENT_SOURCE_DIR}/qemu-mps2/arm-none-eabi.cmake
               -DCMAKE_BUILD_TYPE=MinSizeRel
    BUILD_ALWAYS ON
    INSTALL_COMMAND ""
    USES_TERMINAL_BUILD ON)
  set(IMURIG_QEMU_IMAGE_ELF ${image_dir}/imurig_mps2.elf CACHE INTERNAL "")
endif()
