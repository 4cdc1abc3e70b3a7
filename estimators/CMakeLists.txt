# imurig_estimators: pure math on samples (no I/O, no clocks, no logging).
# Sources are globbed (CONFIGURE_DEPENDS re-globs on every build) so that adding an estimator
# is adding its files; every .cpp in this folder belongs to the library.
file(GLOB IMURIG_ESTIMATOR_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(imurig_estimators STATIC ${IMURIG_ESTIMATOR_SOURCES})
add_library(imurig::estimators ALIAS imurig_estimators)
set_target_properties(imurig_estimators PROPERTIES EXPORT_NAME estimators)
target_include_directories(imurig_estimators PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/imurig>)
target_link_libraries(imurig_estimators PUBLIC Eigen3::Eigen PRIVATE $<BUILD_INTERFACE:imurig_warnings>)
