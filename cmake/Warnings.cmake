# Project-wide warning set, applied per target through imurig_warnings().
add_library(imurig_warnings INTERFACE)
target_compile_options(imurig_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
  -Wnon-virtual-dtor -Wold-style-cast -Wcast-align -Woverloaded-virtual
  -Wdouble-promotion -Wimplicit-fallthrough)
if(IMURIG_WERROR)
  target_compile_options(imurig_warnings INTERFACE -Werror)
endif()
