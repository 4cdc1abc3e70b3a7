# The imurig module firmware for QEMU's mps2-an385 (docs/firmware.md, "The QEMU image"): a
# separate CMake project with the arm-none-eabi toolchain (arm-none-eabi.cmake), configured and
# built by the main project's `qemu_mps2_image` target. Links the firmware core with this
# folder's board code into imurig_mps2.elf, then size_report.sh prints flash and RAM use beside
# the Due's and fails the build above the budget.
cmake_minimum_required(VERSION 3.25)
project(imurig_qemu_mps2 LANGUAGES CXX)

set(IMURIG_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../..)
# Budgets (docs/firmware.md, "Size budget"): a quarter of the Due's 512 KiB flash, and two thirds of
# its 96 KiB RAM including the 16 KiB stack, so the same core fits the Due with room to spare.
set(IMURIG_FLASH_BUDGET 131072 CACHE STRING "Flash (code + read-only data + .data image) budget, bytes")
set(IMURIG_RAM_BUDGET 65536 CACHE STRING "RAM (.data + .bss + stack, without the RAM disk) budget, bytes")

file(GLOB IMURIG_CORE_SOURCES CONFIGURE_DEPENDS ${IMURIG_ROOT}/firmware-protocol/*.cpp
     ${IMURIG_ROOT}/firmware-protocol/firmware/*.cpp)
add_executable(imurig_mps2
  ${IMURIG_CORE_SOURCES}
  startup.cpp main.cpp mps2_hal.cpp ram_storage.cpp bno055_register_model.cpp)
set_target_properties(imurig_mps2 PROPERTIES SUFFIX ".elf")
target_include_directories(imurig_mps2 PRIVATE ${IMURIG_ROOT})
target_compile_features(imurig_mps2 PRIVATE cxx_std_20)
set(IMURIG_MCU -mcpu=cortex-m3 -mthumb)
target_compile_options(imurig_mps2 PRIVATE ${IMURIG_MCU} -Os -g -ffreestanding -fno-exceptions
  -fno-rtti -fno-threadsafe-statics -fno-use-cxa-atexit -ffunction-sections -fdata-sections
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion -Wold-style-cast
  -Wcast-align -Wnon-virtual-dtor -Woverloaded-virtual -Wdouble-promotion -Werror)
# No C++ library and no C start-up code: newlib-nano only for memcpy/memset, libgcc for the
# soft-float and 64-bit division helpers.
target_link_options(imurig_mps2 PRIVATE ${IMURIG_MCU} -nostdlib -Wl,--gc-sections -Wl,-T,${CMAKE_CURRENT_SOURCE_DIR}/mps2.ld
  -Wl,-Map,${CMAKE_CURRENT_BINARY_DIR}/imurig_mps2.map -Wl,--no-warn-rwx-segments)
target_link_libraries(imurig_mps2 PRIVATE -Wl,--start-group c_nano gcc -Wl,--end-group)
set_target_properties(imurig_mps2 PROPERTIES LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mps2.ld)
add_custom_command(TARGET imurig_mps2 POST_BUILD
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/size_report.sh $<TARGET_FILE:imurig_mps2>
          ${IMURIG_FLASH_BUDGET} ${IMURIG_RAM_BUDGET}
  VERBATIM)
