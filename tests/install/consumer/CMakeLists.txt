# A program of another lab tool that uses the installed estimators: what
# tests/install/check_install.sh configures against `cmake --install`'s tree.
cmake_minimum_required(VERSION 3.25)
project(imurig_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(imurig 0.1 REQUIRED)
add_executable(imurig_consumer main.cpp)
target_link_libraries(imurig_consumer PRIVATE imurig::estimators)
