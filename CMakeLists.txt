cmake_minimum_required(VERSION 3.25)
project(imurig VERSION 0.1.0 DESCRIPTION "IMU turntable test rig controller" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# The Python module (python/) links the static libraries into a shared object, so they are
# position independent; without semantic interposition -fPIC code inlines and calls as -fPIE
# code does (Debian's default), so the filters lose nothing.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
add_compile_options(-fno-semantic-interposition)

option(IMURIG_WERROR "Treat warnings as errors" OFF)
option(IMURIG_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(IMURIG_BUILD_TESTS "Build the GoogleTest suite" ON)
option(IMURIG_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(IMURIG_BUILD_FUZZ "Build libFuzzer targets (needs clang)" OFF)

include(GNUInstallDirs)
include(cmake/Version.cmake)
include(cmake/BuildSpeed.cmake)
include(cmake/Warnings.cmake)
include(cmake/Sanitizers.cmake)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(fmt REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(libserialport REQUIRED IMPORTED_TARGET libserialport)
# Boost.Asio is header-only; Debian 12 ships 1.74.
find_package(Boost 1.74 REQUIRED)

# Every target includes from the repository root: #include "estimators/quaternion.hpp".
add_subdirectory(firmware-protocol)
add_subdirectory(estimators)
add_subdirectory(sequences)
add_subdirectory(db)
add_subdirectory(rig)
add_subdirectory(python)
include(cmake/Install.cmake)

if(IMURIG_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

if(IMURIG_BUILD_BENCH)
  add_subdirectory(tests/bench)
endif()

if(IMURIG_BUILD_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

