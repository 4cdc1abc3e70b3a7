# libFuzzer targets (IMURIG_BUILD_FUZZ=ON, the `fuzz` preset: clang++, ASan + UBSan global).
#
# Every tests/fuzz/fuzz_<name>.cpp becomes the target fuzz_<name>, replayed by
# scripts/fuzz_replay.sh over the committed corpus tests/fuzz/corpus/<name>/.
#
# libFuzzer steers by coverage, so the code under test must be instrumented too: the project's
# libraries get -fsanitize=fuzzer-no-link (coverage hooks, no libFuzzer main) and only the fuzz
# targets link with -fsanitize=fuzzer (which brings libFuzzer's main).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "IMURIG_BUILD_FUZZ needs clang (libFuzzer); use the `fuzz` preset")
endif()

foreach(lib imurig_estimators imurig_rig imurig_firmware_protocol imurig_sequences imurig_db)
  get_target_property(lib_type ${lib} TYPE)
  if(NOT lib_type STREQUAL "INTERFACE_LIBRARY")  # an empty library has nothing to instrument
    target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link)
  endif()
endforeach()

file(GLOB IMURIG_FUZZ_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
foreach(source ${IMURIG_FUZZ_SOURCES})
  get_filename_component(target ${source} NAME_WE)
  add_executable(${target} ${source})
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${target} PRIVATE imurig_rig imurig_warnings)
endforeach()
