# A program outside the gbsp tree that uses the installed package: find_package(gbsp),
# link gbsp::formats (which brings gbsp::core), include <gbsp/gbspfile/gbsp_format.h>, <gbsp/bsp/traverse.h>.
cmake_minimum_required(VERSION 3.20)
project(gbsp_consumer LANGUAGES CXX)
# No language standard set here: the gbsp targets carry their C++20 requirement.
find_package(gbsp 0.1 REQUIRED CONFIG)
add_executable(draw_order draw_order.cpp)
target_link_libraries(draw_order PRIVATE gbsp::formats)
