cmake_minimum_required(VERSION 3.25)
project(wavelux VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(WAVELUX_BUILD_TESTS "Build the Catch2 test suite" ON)
option(WAVELUX_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(WAVELUX_WERROR "Treat warnings in project code as errors" ON)
option(WAVELUX_FUZZ "Build the libFuzzer harnesses of the scene loaders (clang; adds ASan + UBSan)" OFF)

# OpenVDB ships only a Find module; append (never prepend) so TBB and OpenEXR keep their
# own config packages.
list(APPEND CMAKE_MODULE_PATH /usr/lib/x86_64-linux-gnu/cmake/OpenVDB)

# TBB before Embree: Embree's package config defines TBB::tbb on its own otherwise.
find_package(TBB CONFIG REQUIRED)
find_package(embree 3 CONFIG REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(OpenEXR CONFIG REQUIRED)
find_package(Imath CONFIG REQUIRED)
find_package(tinyobjloader CONFIG REQUIRED)
# Debian ships tinygltf as a shared library (libtinygltf.so): no TINYGLTF_IMPLEMENTATION here.
find_package(TinyGLTF CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)
find_package(fmt CONFIG REQUIRED)
find_package(PNG REQUIRED)
find_package(meshoptimizer CONFIG REQUIRED)
find_package(Threads REQUIRED)

# Warnings for project code only (never for third-party headers, included as SYSTEM).
add_library(wavelux_warnings INTERFACE)
target_compile_options(wavelux_warnings INTERFACE -Wall -Wextra -Wno-unknown-pragmas)
if(WAVELUX_WERROR)
  target_compile_options(wavelux_warnings INTERFACE -Werror)
endif()

if(WAVELUX_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "WAVELUX_FUZZ needs clang (CXX=clang++; Debian: clang, libclang-rt-14-dev)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

if(WAVELUX_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

add_subdirectory(lib)
add_subdirectory(clustering)
add_subdirectory(radiance)
add_subdirectory(lib/pipeline)
add_subdirectory(tools)

if(WAVELUX_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(WAVELUX_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
