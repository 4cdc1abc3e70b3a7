# `cmake --install`: the `rig` program, the libraries with their public headers (under
# include/imurig, so includes read as in the source tree: "estimators/registry.hpp"), exported
# namespaced targets with a package config for find_package(imurig), the shipped campaigns, the
# licence and the attribution of the shipped data.
include(CMakePackageConfigHelpers)

set(IMURIG_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/imurig)

install(TARGETS imurig_estimators imurig_firmware_protocol imurig_sequences imurig_db imurig_rig
  EXPORT imurigTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/imurig)
install(TARGETS rig RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

foreach(dir estimators firmware-protocol sequences db rig)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${dir}/
    DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/imurig/${dir}
    FILES_MATCHING PATTERN "*.hpp"
    PATTERN "arduino" EXCLUDE
    PATTERN "cli" EXCLUDE)
endforeach()

install(EXPORT imurigTargets NAMESPACE imurig:: DESTINATION ${IMURIG_INSTALL_CMAKEDIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/imurigConfig.cmake.in
  ${PROJECT_BINARY_DIR}/imurigConfig.cmake INSTALL_DESTINATION ${IMURIG_INSTALL_CMAKEDIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/imurigConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/imurigConfig.cmake ${PROJECT_BINARY_DIR}/imurigConfigVersion.cmake
  DESTINATION ${IMURIG_INSTALL_CMAKEDIR})

file(GLOB IMURIG_SHIPPED_CAMPAIGNS ${PROJECT_SOURCE_DIR}/sequences/*.toml)
install(FILES ${IMURIG_SHIPPED_CAMPAIGNS} DESTINATION ${CMAKE_INSTALL_DATADIR}/imurig/sequences)
install(FILES ${PROJECT_SOURCE_DIR}/LICENSE ${PROJECT_SOURCE_DIR}/README.md
  DESTINATION ${CMAKE_INSTALL_DOCDIR})
