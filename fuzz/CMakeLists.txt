# The libFuzzer targets on their own (scripts/fuzz.sh configures this folder with clang):
#   cmake -S fuzz -B build/fuzz && cmake --build build/fuzz --target <name>_fuzz
# The project is included as it is, and each fuzz/*_fuzz.cc links only the layers its reader
# lives in (io, or sim for the scenario and motion readers, which also brings io), so the
# fuzz build compiles math, earth, imu, ins, io and sim with coverage instrumentation, not the
# estimators (filter, graph, eval, pipeline), which no reader calls. The root's
# -DMEMSGINS_FUZZ=ON targets (linked with everything) are the same harnesses.
cmake_minimum_required(VERSION 3.20)
project(memsgins_fuzz LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

set(MEMSGINS_BUILD_TESTS OFF CACHE BOOL "" FORCE)
set(MEMSGINS_BUILD_BENCHMARKS OFF CACHE BOOL "" FORCE)
set(MEMSGINS_FUZZ OFF CACHE BOOL "" FORCE)
add_subdirectory(${CMAKE_CURRENT_SOURCE_DIR}/.. memsgins)

file(GLOB fsrcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_fuzz.cc)
foreach(f ${fsrcs})
  get_filename_component(fname ${f} NAME_WE)
  add_executable(${fname} ${f})
  target_compile_options(${fname} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(${fname} PRIVATE -fsanitize=fuzzer,address,undefined)
  if(fname MATCHES "^(scenario|motion_csv)_fuzz$")
    target_link_libraries(${fname} PRIVATE memsgins_sim)
  else()
    target_link_libraries(${fname} PRIVATE memsgins_io)
  endif()
endforeach()
