# Degenerate and malformed input: the convex partition, the brush closedness check, the
# input preparation's repairs and errors, and the OBJ reader's diagnostics and its parallel parse.
add_executable(gbsp_robust_input_tests prepare_test.cpp partition_test.cpp obj_reader_test.cpp obj_parallel_test.cpp)
target_link_libraries(gbsp_robust_input_tests PRIVATE gbsp_compile gbsp_formats GTest::gtest GTest::gtest_main)
target_compile_definitions(gbsp_robust_input_tests PRIVATE GBSP_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
gtest_discover_tests(gbsp_robust_input_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "robust_input")
