# Mesh work on brushes: merging coplanar adjacent triangles back into convex polygons.
# OpenMesh: a half-edge mesh with edge removal that keeps the face loops consistent, so the
# merge is a sequence of "remove the edge between two faces" operations on real topology.
find_package(OpenMesh CONFIG REQUIRED)

add_library(gbsp_mesh merge_coplanar.cpp)
add_library(gbsp::mesh ALIAS gbsp_mesh)
target_link_libraries(gbsp_mesh PUBLIC gbsp_core PRIVATE OpenMeshCore)
# OpenMesh's headers use M_PI and friends.
target_compile_definitions(gbsp_mesh PRIVATE _USE_MATH_DEFINES)
