cmake_minimum_required(VERSION 3.25)
project(hertzcont VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(HERTZCONT_WERROR "Treat compiler warnings as errors in our own targets" OFF)
option(HERTZCONT_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(HERTZCONT_BUILD_TESTS "Build the tests" ON)
option(HERTZCONT_BUILD_BENCH "Build the benchmarks" ON)
# A fully static CLI starts ~5 ms faster (no dynamic loading or relocation: 12.8 instead of
# 17.6 ms per `jumps` process here). Needs the static archives Debian's -dev packages ship;
# without them, or with the sanitizers, the CLI links dynamically.
option(HERTZCONT_STATIC_CLI "Link the hertzcont command-line app statically" ON)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(SUNDIALS 6.4 REQUIRED COMPONENTS cvode cvodes)
find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

# Flags for the project's own targets only (never for third-party code).
add_library(hertzcont_warnings INTERFACE)
target_compile_options(hertzcont_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
  -Wconversion -Wno-sign-conversion -Wnon-virtual-dtor -Woverloaded-virtual)
if(HERTZCONT_WERROR)
  target_compile_options(hertzcont_warnings INTERFACE -Werror)
endif()
if(HERTZCONT_SANITIZE)
  target_compile_options(hertzcont_warnings INTERFACE -fsanitize=address,undefined
    -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  target_link_options(hertzcont_warnings INTERFACE -fsanitize=address,undefined)
endif()

add_subdirectory(lib)
add_subdirectory(apps)
if(HERTZCONT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
  add_subdirectory(examples)
endif()
if(HERTZCONT_BUILD_BENCH AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
