add_library(gg_common
  scene.cpp initial_conditions.cpp sample_schedule.cpp observer_set.cpp driver.cpp signals.cpp
  observers/energy.cpp observers/distributions.cpp observers/correlations.cpp observers/mixture.cpp observers/shear.cpp
  analysis/theory.cpp analysis/fits.cpp analysis/fft.cpp analysis/viscoelastic.cpp analysis/mixture.cpp analysis/mixture_cooling.cpp analysis/cooling_theory.cpp analysis/steady.cpp analysis/shear_flow.cpp
  io/h5.cpp io/h5md_writer.cpp io/summary.cpp io/checkpoint.cpp io/files.cpp io/export.cpp)
target_include_directories(gg_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(gg_common PUBLIC fmt::fmt PRIVATE tomlplusplus::tomlplusplus CLI11::CLI11
  ${HDF5_C_LIBRARIES})
target_include_directories(gg_common PRIVATE ${HDF5_C_INCLUDE_DIRS})
target_compile_definitions(gg_common PRIVATE ${HDF5_C_DEFINITIONS})
