add_library(gg_edmd engine.cpp loops_driven.cpp loops_elastic_below.cpp loops_viscoelastic.cpp loops_mixture.cpp loops_sheared.cpp pair_scan.cpp)
target_include_directories(gg_edmd PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_SOURCE_DIR})
target_link_libraries(gg_edmd PUBLIC gg_common)

add_executable(edmd main.cpp)
target_link_libraries(edmd PRIVATE gg_edmd)

# The pair-scan kernels promise the same bits on every machine: no fused multiply-adds, even
# where the target has them (GG_NATIVE).
set_source_files_properties(pair_scan.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
