cmake_minimum_required(VERSION 3.25)
project(granular_gas VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(GG_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(GG_NATIVE "Optimise for the build machine (-march=native)" OFF)
option(GG_OPENMP "OpenMP threads for softdem (run --threads N; same results for any N)" ON)
option(GG_BUILD_TESTS "Build the GoogleTest suite" ON)
option(GG_BUILD_BENCH "Build the Google Benchmark programs" ON)
set(GG_PYTHON "AUTO" CACHE STRING "Build the Python module granular_gas: AUTO (when pybind11 is installed), ON, OFF")
set_property(CACHE GG_PYTHON PROPERTY STRINGS AUTO ON OFF)

add_compile_options(-Wall -Wextra -Wpedantic -Wshadow)
if(GG_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(GG_NATIVE)
  add_compile_options(-march=native)
endif()

find_package(HDF5 REQUIRED COMPONENTS C)
find_package(tomlplusplus REQUIRED)
find_package(fmt REQUIRED)
find_package(CLI11 CONFIG REQUIRED)

# Git revision, stored in every output file.
execute_process(COMMAND git rev-parse --short=12 HEAD
                WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
                OUTPUT_VARIABLE GG_GIT_REVISION OUTPUT_STRIP_TRAILING_WHITESPACE
                ERROR_QUIET)
if(NOT GG_GIT_REVISION)
  set(GG_GIT_REVISION "unknown")
endif()
set(GG_BUILD_FLAVOUR "")
if(GG_SANITIZE)
  string(APPEND GG_BUILD_FLAVOUR ", ASan/UBSan")
endif()
if(GG_NATIVE)
  string(APPEND GG_BUILD_FLAVOUR ", -march=native")
endif()
configure_file(common/version.hpp.in ${CMAKE_BINARY_DIR}/generated/version.hpp @ONLY)

add_subdirectory(common)
add_subdirectory(edmd)
add_subdirectory(softdem)
# The Python module (python/): not in sanitizer builds (the interpreter would need the ASan runtime
# preloaded).
if(NOT GG_PYTHON STREQUAL "OFF" AND NOT GG_SANITIZE)
  if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python COMPONENTS Interpreter Development.Module QUIET)
  find_package(pybind11 CONFIG QUIET)
  if(pybind11_FOUND AND Python_FOUND)
    add_subdirectory(python)
  elseif(GG_PYTHON STREQUAL "ON")
    message(FATAL_ERROR "GG_PYTHON=ON: pybind11 or the Python headers are missing (apt-get install pybind11-dev python3-dev)")
  else()
    message(STATUS "granular_gas Python module not built: pybind11 or the Python headers are missing "
                   "(apt-get install pybind11-dev python3-dev, or -DGG_PYTHON=OFF to silence this)")
  endif()
endif()
if(GG_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# cmake --install BUILD --prefix DIR: the engines in bin/, the docs, scenes and study scripts in
# share/granular-gas/. No CMake package of the C++ core: its libraries are internal, static and
# change with every session; the stable interfaces are the command line and the H5MD files
# (docs/decisions.md 29).
include(GNUInstallDirs)
install(TARGETS edmd softdem RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# Docs beside the data, under the one name granular-gas (GNUInstallDirs would say share/doc/granular_gas).
install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/granular-gas)
install(FILES README.md DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/granular-gas)
install(DIRECTORY studies/scenes DESTINATION ${CMAKE_INSTALL_DATADIR}/granular-gas)
install(PROGRAMS studies/plot_run.py DESTINATION ${CMAKE_INSTALL_DATADIR}/granular-gas/studies)
install(FILES studies/lib/plotting.py DESTINATION ${CMAKE_INSTALL_DATADIR}/granular-gas/studies/lib)

