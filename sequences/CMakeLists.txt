# imurig_sequences: the campaign sequence model, its TOML parser and validator. The shipped
# campaigns (*.toml) live beside the code.
file(GLOB_RECURSE IMURIG_SEQ_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(NOT IMURIG_SEQ_SOURCES)
  # Nothing built yet: an empty interface library keeps dependents linking.
  add_library(imurig_sequences INTERFACE)
  return()
endif()
add_library(imurig_sequences STATIC ${IMURIG_SEQ_SOURCES})
target_include_directories(imurig_sequences PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(imurig_sequences PUBLIC imurig_estimators tomlplusplus::tomlplusplus fmt::fmt
  PRIVATE imurig_warnings)
# Where the shipped campaigns are, for tests and for `rig plan table4` shorthands.
target_compile_definitions(imurig_sequences PUBLIC
  IMURIG_SEQUENCES_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
