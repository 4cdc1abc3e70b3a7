find_package(benchmark REQUIRED)
file(GLOB IMURIG_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(IMURIG_BENCH_SOURCES)
  add_executable(imurig_bench ${IMURIG_BENCH_SOURCES})
  target_link_libraries(imurig_bench PRIVATE imurig_rig benchmark::benchmark_main imurig_warnings)
  # bench_rcf_broad.cpp reads a BROAD trial unpacked by tests/CMakeLists.txt.
  target_compile_definitions(imurig_bench PRIVATE
    IMURIG_BROAD_DIR="${CMAKE_BINARY_DIR}/tests/data/broad")
endif()
