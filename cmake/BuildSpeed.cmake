# Build-time levers, measured in docs/development.md ("Where the build time goes"). Included
# before any target is defined, because CMake reads CMAKE_UNITY_BUILD when a target is created.

# Unity build: each target's sources compiled in batches of IMURIG_UNITY_BATCH files, so the
# heavy headers (Eigen, Asio, CLI11, fmt, nlohmann-json, GoogleTest) are parsed once per batch
# instead of once per file. Sources that cannot share a batch set SKIP_UNITY_BUILD_INCLUSION.
option(IMURIG_UNITY "Compile each target's sources in batches (CMake unity build)" ON)
set(IMURIG_UNITY_BATCH 8 CACHE STRING "Source files per unity batch")
if(IMURIG_UNITY)
  set(CMAKE_UNITY_BUILD ON)
  set(CMAKE_UNITY_BUILD_BATCH_SIZE ${IMURIG_UNITY_BATCH})
endif()

# mold links the test programs several times faster than GNU ld; both GCC 12 and clang 14 take
# -fuse-ld=mold. Without mold the default linker is used.
option(IMURIG_USE_MOLD "Link with mold when it is installed" ON)
find_program(IMURIG_MOLD mold)
if(IMURIG_USE_MOLD AND IMURIG_MOLD)
  add_link_options(-fuse-ld=mold)
endif()

# ccache for warm rebuilds (a changed branch, a second checkout). A cold build does not need it.
option(IMURIG_USE_CCACHE "Compile through ccache when it is installed" ON)
find_program(IMURIG_CCACHE ccache)
if(IMURIG_USE_CCACHE AND IMURIG_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${IMURIG_CCACHE})
endif()
