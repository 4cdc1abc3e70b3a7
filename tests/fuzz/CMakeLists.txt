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

# What each target exercises, so that the fuzz build compiles only that (a target without an entry
# links all of imurig_rig). Keeps CI's third full build of the tree out of the fuzz replay.
set(FUZZ_frame_decoder_LIBS imurig_firmware_protocol)
set(FUZZ_recording_decoder_SOURCES ${PROJECT_SOURCE_DIR}/rig/module/recording_decoder.cpp)
set(FUZZ_recording_decoder_LIBS imurig_firmware_protocol Eigen3::Eigen fmt::fmt)
set(FUZZ_recording_csv_SOURCES ${PROJECT_SOURCE_DIR}/rig/io/recording_csv.cpp
  ${PROJECT_SOURCE_DIR}/rig/io/float_format.cpp ${PROJECT_SOURCE_DIR}/rig/io/text_file.cpp)
# Of the estimators these two need only the quaternion helpers (q_enu_ned, from_euler_zyx): the
# sources are named so that the fuzz build never compiles the whole estimator library (its
# eigen-solver files take minutes each under clang + ASan).
set(FUZZ_recording_csv_SOURCES ${FUZZ_recording_csv_SOURCES}
  ${PROJECT_SOURCE_DIR}/estimators/quaternion.cpp)
set(FUZZ_recording_csv_LIBS Eigen3::Eigen)
file(GLOB FUZZ_sequence_parser_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/sequences/*.cpp)
list(APPEND FUZZ_sequence_parser_SOURCES ${PROJECT_SOURCE_DIR}/estimators/quaternion.cpp)
set(FUZZ_sequence_parser_LIBS tomlplusplus::tomlplusplus fmt::fmt Eigen3::Eigen)
set(FUZZ_sequence_parser_DEFINES IMURIG_SEQUENCES_DIR="${PROJECT_SOURCE_DIR}/sequences")
set(FUZZ_zaber_codec_SOURCES ${PROJECT_SOURCE_DIR}/rig/devices/turntable/zaber_codec.cpp
  ${PROJECT_SOURCE_DIR}/rig/devices/turntable/zaber_errors.cpp
  ${PROJECT_SOURCE_DIR}/rig/devices/turntable/turntable.cpp
  ${PROJECT_SOURCE_DIR}/rig/transport/rig_clock.cpp)
set(FUZZ_zaber_codec_LIBS Boost::boost fmt::fmt)

add_custom_target(fuzz_all)
file(GLOB IMURIG_FUZZ_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
foreach(source ${IMURIG_FUZZ_SOURCES})
  get_filename_component(target ${source} NAME_WE)
  string(REGEX REPLACE "^fuzz_" "" name ${target})
  add_executable(${target} ${source} ${FUZZ_${name}_SOURCES})
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(${target} PRIVATE BOOST_ASIO_NO_DEPRECATED BOOST_ASIO_DISABLE_TIMERFD
    ${FUZZ_${name}_DEFINES})
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  if(DEFINED FUZZ_${name}_LIBS)
    target_link_libraries(${target} PRIVATE ${FUZZ_${name}_LIBS} imurig_warnings)
  else()
    target_link_libraries(${target} PRIVATE imurig_rig imurig_warnings)
  endif()
  add_dependencies(fuzz_all ${target})
endforeach()
