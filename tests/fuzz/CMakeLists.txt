# libFuzzer targets, built in the sanitizer tree (the `asan` preset: clang, ASan + UBSan global)
# beside the tests, so CI compiles the tree under sanitizers once.
#
# Every tests/fuzz/fuzz_<name>.cpp becomes the target fuzz_<name>, replayed by
# scripts/fuzz_replay.sh over the committed corpus tests/fuzz/corpus/<name>/.
#
# libFuzzer steers by coverage, so the code under test must be instrumented too. Each target
# compiles the sources it exercises itself, with -fsanitize=fuzzer (coverage hooks and libFuzzer's
# main); the project's libraries, which the tests link, stay free of coverage hooks.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "IMURIG_BUILD_FUZZ needs clang (libFuzzer); use the `asan` preset")
endif()

# What each target exercises: the sources compiled into it and the libraries it links.
file(GLOB FUZZ_frame_decoder_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/firmware-protocol/*.cpp)
set(FUZZ_frame_decoder_LIBS "")  # freestanding code: nothing to link
set(FUZZ_recording_decoder_SOURCES ${PROJECT_SOURCE_DIR}/rig/module/recording_decoder.cpp)
set(FUZZ_recording_decoder_SOURCES ${FUZZ_recording_decoder_SOURCES} ${FUZZ_frame_decoder_SOURCES})
set(FUZZ_recording_decoder_LIBS Eigen3::Eigen fmt::fmt)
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
set(FUZZ_sequence_parser_DEFINES IMURIG_SEQUENCES_DIR="${PROJECT_SOURCE_DIR}/sequences"
  IMURIG_INSTALL_DATADIR="${CMAKE_INSTALL_DATADIR}")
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
  if(NOT DEFINED FUZZ_${name}_LIBS)
    message(FATAL_ERROR "tests/fuzz: ${target} needs FUZZ_${name}_SOURCES and FUZZ_${name}_LIBS")
  endif()
  target_link_libraries(${target} PRIVATE ${FUZZ_${name}_LIBS} imurig_warnings)
  add_dependencies(fuzz_all ${target})
endforeach()
