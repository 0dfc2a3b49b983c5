add_library(gg_edmd engine.cpp)
target_include_directories(gg_edmd PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_SOURCE_DIR})
target_link_libraries(gg_edmd PUBLIC gg_common)

add_executable(edmd main.cpp)
target_link_libraries(edmd PRIVATE gg_edmd)
