# The twin's external policies in C, one program per scenario; libc only (the Zenoh session, SHA3 and JSON
# are in this folder: zenoh_wire.h says why not zenoh-pico).
#   cmake -S examples/c_client -B build/c_client && cmake --build build/c_client
cmake_minimum_required(VERSION 3.13)
project(twin_c_client C)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

add_library(twin_participant STATIC participant.c zenoh_wire.c sha3.c json.c)
target_compile_options(twin_participant PRIVATE -Wall -Wextra -Werror)
target_link_libraries(twin_participant PUBLIC m)

foreach(scenario reaching hallway home)
  add_executable(${scenario}_client ${scenario}_client.c)
  target_compile_options(${scenario}_client PRIVATE -Wall -Wextra -Werror)
  target_link_libraries(${scenario}_client PRIVATE twin_participant)
endforeach()
