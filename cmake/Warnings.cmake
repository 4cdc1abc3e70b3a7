# Project-wide warning set, applied per target through imurig_warnings().
add_library(imurig_warnings INTERFACE)
target_compile_options(imurig_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
  -Wnon-virtual-dtor -Wold-style-cast -Wcast-align -Woverloaded-virtual
  -Wdouble-promotion -Wimplicit-fallthrough)
if(IMURIG_WERROR)
  target_compile_options(imurig_warnings INTERFACE -Werror)
endif()
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  # GCC 12 reports false -Wrestrict/-Wstringop-overflow in libstdc++'s std::string at -O3
  # (GCC PR105329, PR105651) and false -Wmaybe-uninitialized on std::variant of std::string in
  # initializer lists (GCC PR107919); they fire inside the standard library, not in our code.
  target_compile_options(imurig_warnings INTERFACE -Wno-restrict -Wno-stringop-overflow
    -Wno-maybe-uninitialized)
endif()
