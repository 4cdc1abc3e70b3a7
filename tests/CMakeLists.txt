include(GoogleTest)

# One test executable per folder of tests/, mirroring the tree.
function(imurig_test_suite name dir)
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*.cpp)
  if(NOT sources)
    return()
  endif()
  add_executable(${name} ${sources})
  target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest GTest::gtest_main imurig_warnings)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    IMURIG_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
    IMURIG_RIG_EXE="$<TARGET_FILE:rig>")
  add_dependencies(${name} rig)  # CLI tests run the built `rig`
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 120)
endfunction()

imurig_test_suite(test_estimators estimators imurig_estimators imurig_rig)
imurig_test_suite(test_rig rig imurig_rig)
imurig_test_suite(test_sequences sequences imurig_sequences imurig_rig)
imurig_test_suite(test_db db imurig_db imurig_rig)
imurig_test_suite(test_firmware_protocol firmware-protocol imurig_firmware_protocol imurig_rig)
imurig_test_suite(test_robustness robustness imurig_rig)

# Filter development driver on recordings with truth (tests/tools/broad_eval.cpp): not a test.
add_executable(broad_eval tools/broad_eval.cpp)
target_link_libraries(broad_eval PRIVATE imurig_estimators imurig_warnings)

# The BROAD trials (tests/data/broad/README.md) are kept xz-compressed in the repository and
# unpacked into the build folder at configure time for the accuracy test and broad_eval.
set(IMURIG_BROAD_DIR ${CMAKE_CURRENT_BINARY_DIR}/data/broad)
file(GLOB IMURIG_BROAD_XZ ${CMAKE_CURRENT_SOURCE_DIR}/data/broad/*.csv.xz)
file(MAKE_DIRECTORY ${IMURIG_BROAD_DIR})
foreach(xz ${IMURIG_BROAD_XZ})
  get_filename_component(name ${xz} NAME)
  string(REGEX REPLACE "\\.xz$" "" csv ${name})
  if(NOT EXISTS ${IMURIG_BROAD_DIR}/${csv} OR ${xz} IS_NEWER_THAN ${IMURIG_BROAD_DIR}/${csv})
    execute_process(COMMAND xz -dc ${xz} OUTPUT_FILE ${IMURIG_BROAD_DIR}/${csv}
                    RESULT_VARIABLE xz_result)
    if(NOT xz_result EQUAL 0)
      message(FATAL_ERROR "unpacking ${xz} failed (xz-utils installed?)")
    endif()
  endif()
endforeach()
if(TARGET test_estimators)
  target_compile_definitions(test_estimators PRIVATE IMURIG_BROAD_DIR="${IMURIG_BROAD_DIR}")
endif()

# The module firmware on QEMU's mps2-an385 (tests/qemu/). QemuModule.* need the image that builds
# with IMURIG_QEMU_IMAGE (the dev preset) and QEMU; without either they fail saying what to
# install (the asan preset, which builds no image, leaves them out by name). The image's portable
# pieces (the motion feed, the RAM disk, compiled for the host here) are tested in every build.
imurig_test_suite(test_qemu qemu imurig_rig)
target_sources(test_qemu PRIVATE ${PROJECT_SOURCE_DIR}/firmware-protocol/qemu-mps2/ram_storage.cpp)
if(TARGET qemu_mps2_image)
  add_dependencies(test_qemu qemu_mps2_image)
endif()

# Optimised build only (a sanitized shared object cannot load into an uninstrumented python3,
# and installing a sanitized tree proves nothing more).
if(NOT IMURIG_SANITIZE)
  # The Python module (python/) against the `rig` of the same build, with the system python3.
  # Fails (never skips) when the module was not built: the message says what to install.
  if(NOT IMURIG_PYTHON_EXECUTABLE)
    set(IMURIG_PYTHON_EXECUTABLE /usr/bin/python3)
  endif()
  add_test(NAME Python.imurig
    COMMAND ${IMURIG_PYTHON_EXECUTABLE} -m unittest -v test_imurig
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(Python.imurig PROPERTIES ENVIRONMENT
    "PYTHONPATH=${IMURIG_PYTHON_MODULE_DIR};IMURIG_RIG_EXE=$<TARGET_FILE:rig>;PYTHONDONTWRITEBYTECODE=1")
  # `cmake --install` into a scratch prefix, then a consumer built with find_package(imurig).
  add_test(NAME Install.FindPackageConsumer
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/check_install.sh ${PROJECT_BINARY_DIR}
      ${PROJECT_SOURCE_DIR})
endif()
