# Which faces are drawn where brushes meet (docs/quake-map.md, "Which faces are drawn"): liquid
# CSG, faces drawn from both sides, the brush order and _chop_order, _mirrorinside, _noclipfaces;
# each asked of a small map in tests/maps/ as qbsp's users ask it (the face drawn at a point, its
# texture, the contents at a point, sealed or not), with the oracle on every compile.
add_executable(gbsp_face_rules_tests face_rules_test.cpp)
target_link_libraries(gbsp_face_rules_tests PRIVATE gbsp_compile gbsp_formats GTest::gtest GTest::gtest_main)
target_compile_definitions(gbsp_face_rules_tests PRIVATE GBSP_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
gtest_discover_tests(gbsp_face_rules_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS faces)
