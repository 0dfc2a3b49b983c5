# The Python module granular_gas (docs/python.md): the package's .py files and the extension
# granular_gas/_core, built into BUILD/python (PYTHONPATH=BUILD/python imports it) and installed
# under the prefix's Debian python3 path. The extension is built from the engines' own sources,
# compiled again as position-independent code, so that the engines' executables stay as they are.
# Debian's /usr/bin/python3, where numpy and h5py import (another python3 may come first on PATH).
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
set(PYBIND11_FINDPYTHON ON)

set(gg_py_sources "")
foreach(lib gg_common gg_edmd gg_softdem)
  get_target_property(srcs ${lib} SOURCES)
  get_target_property(dir ${lib} SOURCE_DIR)
  foreach(src ${srcs})
    list(APPEND gg_py_sources ${dir}/${src})
  endforeach()
endforeach()

pybind11_add_module(gg_python MODULE NO_EXTRAS module.cpp ${gg_py_sources})
set_target_properties(gg_python PROPERTIES OUTPUT_NAME _core
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python/granular_gas)
target_include_directories(gg_python PRIVATE ${CMAKE_SOURCE_DIR} ${CMAKE_SOURCE_DIR}/common
                           ${CMAKE_SOURCE_DIR}/edmd ${CMAKE_SOURCE_DIR}/softdem ${CMAKE_BINARY_DIR}/generated
                           ${HDF5_C_INCLUDE_DIRS})
target_compile_definitions(gg_python PRIVATE ${HDF5_C_DEFINITIONS})
target_link_libraries(gg_python PRIVATE fmt::fmt tomlplusplus::tomlplusplus CLI11::CLI11 ${HDF5_C_LIBRARIES})
if(GG_OPENMP)
  find_package(OpenMP REQUIRED COMPONENTS CXX)
  target_link_libraries(gg_python PRIVATE OpenMP::OpenMP_CXX)
endif()
set_source_files_properties(${CMAKE_SOURCE_DIR}/edmd/pair_scan.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")

# The package's Python files next to the extension.
file(GLOB gg_py_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/granular_gas/*.py)
foreach(f ${gg_py_files})
  get_filename_component(name ${f} NAME)
  configure_file(${f} ${CMAKE_BINARY_DIR}/python/granular_gas/${name} COPYONLY)
endforeach()

set(GG_PYTHON_INSTALL_DIR "lib/python3/dist-packages" CACHE STRING
    "where the Python package goes under the install prefix (Debian's path for /usr/bin/python3)")
install(TARGETS gg_python LIBRARY DESTINATION ${GG_PYTHON_INSTALL_DIR}/granular_gas)
install(FILES ${gg_py_files} DESTINATION ${GG_PYTHON_INSTALL_DIR}/granular_gas)
