add_library(gg_softdem engine.cpp)
target_include_directories(gg_softdem PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_SOURCE_DIR})
target_link_libraries(gg_softdem PUBLIC gg_common)

add_executable(softdem main.cpp)
target_link_libraries(softdem PRIVATE gg_softdem)
