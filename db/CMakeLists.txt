# imurig_db: the SQLite schema (versioned migrations) and the store the engine writes to.
file(GLOB_RECURSE IMURIG_DB_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(NOT IMURIG_DB_SOURCES)
  # Nothing built yet: an empty interface library keeps dependents linking.
  add_library(imurig_db INTERFACE)
  return()
endif()
add_library(imurig_db STATIC ${IMURIG_DB_SOURCES})
add_library(imurig::db ALIAS imurig_db)
set_target_properties(imurig_db PROPERTIES EXPORT_NAME db)
target_include_directories(imurig_db PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/imurig>)
target_link_libraries(imurig_db PUBLIC imurig_estimators imurig_firmware_protocol SQLite::SQLite3 fmt::fmt
  nlohmann_json::nlohmann_json PRIVATE $<BUILD_INTERFACE:imurig_warnings>)
