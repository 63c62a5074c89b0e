cmake_minimum_required(VERSION 3.20)
project(query_map LANGUAGES CXX)

# The reader alone: finds zlib, never CGAL, TBB, OpenMesh, draco or nlohmann-json.
find_package(gbsp 0.1 REQUIRED COMPONENTS reader)

add_executable(query_map query_map.cpp)
target_link_libraries(query_map PRIVATE gbsp::reader)
