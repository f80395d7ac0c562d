# C++17 examples of the hrc C ABI (include/hrc.h). Build the library first:
#   cargo build --release -p hrc-ffi
# then: cmake -S examples/cpp -B build/cpp -DHRC_LINK=static && cmake --build build/cpp
# HRC_LIB_DIR defaults to the workspace's target/release.
cmake_minimum_required(VERSION 3.16)
project(hrc_examples CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

get_filename_component(HRC_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)
set(HRC_LIB_DIR "${HRC_ROOT}/target/release" CACHE PATH "directory of libhrc_ffi.a / libhrc_ffi.so")
set(HRC_LINK "static" CACHE STRING "link hrc statically (static) or dynamically (shared)")
set(HRC_SANITIZE "" CACHE STRING "e.g. address: build the examples with -fsanitize=...")

if(HRC_LINK STREQUAL "shared")
  # The cdylib's SONAME is libhrc.so.0 (crates/hrc-ffi/build.rs): the loader looks for that name, so
  # it is linked to the built file in this build folder, which the examples' RPATH names.
  file(CREATE_LINK "${HRC_LIB_DIR}/libhrc_ffi.so" "${CMAKE_CURRENT_BINARY_DIR}/libhrc.so.0" SYMBOLIC)
  add_library(hrc SHARED IMPORTED)
  set_target_properties(hrc PROPERTIES IMPORTED_LOCATION "${HRC_LIB_DIR}/libhrc_ffi.so"
    IMPORTED_SONAME "libhrc.so.0")
else()
  add_library(hrc STATIC IMPORTED)
  set_target_properties(hrc PROPERTIES IMPORTED_LOCATION "${HRC_LIB_DIR}/libhrc_ffi.a")
  # What a Rust staticlib needs from the system (rustc --print native-static-libs).
  set_target_properties(hrc PROPERTIES INTERFACE_LINK_LIBRARIES "pthread;dl;m;rt;util")
endif()
target_include_directories(hrc INTERFACE "${HRC_ROOT}/include")

foreach(ex rt_loop franka_style rt_panda)
  add_executable(${ex} ${ex}.cpp)
  target_link_libraries(${ex} PRIVATE hrc)
  target_compile_options(${ex} PRIVATE -Wall -Wextra -Werror)
  if(HRC_SANITIZE)
    target_compile_options(${ex} PRIVATE -fsanitize=${HRC_SANITIZE} -fno-omit-frame-pointer)
    target_link_options(${ex} PRIVATE -fsanitize=${HRC_SANITIZE})
  endif()
  if(HRC_LINK STREQUAL "shared")
    set_target_properties(${ex} PROPERTIES BUILD_RPATH "${CMAKE_CURRENT_BINARY_DIR}")
  endif()
endforeach()
