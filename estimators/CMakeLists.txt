# imurig_estimators: pure math on samples (no I/O, no clocks, no logging).
# Sources are globbed (CONFIGURE_DEPENDS re-globs on every build) so that adding an estimator
# is adding its files; every .cpp in this folder belongs to the library.
file(GLOB IMURIG_ESTIMATOR_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(imurig_estimators STATIC ${IMURIG_ESTIMATOR_SOURCES})
target_include_directories(imurig_estimators PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(imurig_estimators PUBLIC Eigen3::Eigen PRIVATE imurig_warnings)
