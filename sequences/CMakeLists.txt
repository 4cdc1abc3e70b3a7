# imurig_sequences: the campaign sequence model, its TOML parser and validator. The shipped
# campaigns (*.toml) live beside the code.
file(GLOB_RECURSE IMURIG_SEQ_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(NOT IMURIG_SEQ_SOURCES)
  # Nothing built yet: an empty interface library keeps dependents linking.
  add_library(imurig_sequences INTERFACE)
  return()
endif()
add_library(imurig_sequences STATIC ${IMURIG_SEQ_SOURCES})
add_library(imurig::sequences ALIAS imurig_sequences)
set_target_properties(imurig_sequences PROPERTIES EXPORT_NAME sequences)
target_include_directories(imurig_sequences PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/imurig>)
target_link_libraries(imurig_sequences PUBLIC imurig_estimators tomlplusplus::tomlplusplus fmt::fmt
  PRIVATE $<BUILD_INTERFACE:imurig_warnings>)
# Where the shipped campaigns are, for tests and for `rig plan table4` shorthands.
# An installed `rig` finds them under share/imurig/sequences beside its bin/ (shipped_sequences_dir()).
target_compile_definitions(imurig_sequences PUBLIC
  $<BUILD_INTERFACE:IMURIG_SEQUENCES_DIR="${CMAKE_CURRENT_SOURCE_DIR}">
  PRIVATE IMURIG_INSTALL_DATADIR="${CMAKE_INSTALL_DATADIR}")
