# The `imurig` Python module (pybind11, Debian's pybind11-dev and python3-dev; numpy at run time):
# docs/python.md. Built when pybind11 is found, for the system python3 (/usr/bin/python3).
if(IMURIG_SANITIZE)
  return()  # a sanitized shared object does not load into an uninstrumented python3
endif()
# The system python3, not one first on PATH (pyenv, a venv): Debian's python3-numpy is its numpy.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
set(PYBIND11_FINDPYTHON ON)  # pybind11 then uses CMake's FindPython (Python_EXECUTABLE)
find_package(pybind11 CONFIG QUIET)
if(NOT pybind11_FOUND)
  message(STATUS "imurig Python module: not built (needs pybind11-dev and python3-dev: scripts/setup.sh)")
  return()
endif()

file(GLOB IMURIG_PYTHON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
pybind11_add_module(imurig_python MODULE ${IMURIG_PYTHON_SOURCES})
set_target_properties(imurig_python PROPERTIES OUTPUT_NAME imurig
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(imurig_python PRIVATE imurig_rig imurig_warnings)
set(IMURIG_PYTHON_MODULE_DIR ${CMAKE_CURRENT_BINARY_DIR} PARENT_SCOPE)
set(IMURIG_PYTHON_EXECUTABLE ${Python_EXECUTABLE} PARENT_SCOPE)
install(TARGETS imurig_python LIBRARY DESTINATION
  ${CMAKE_INSTALL_LIBDIR}/python3/dist-packages)
