# The `slow` label (slow_tests.cmake). This folder is added last (from the root CMakeLists.txt,
# after tests/ and bench/): ctest includes the label file after every other folder's tests,
# the GoogleTest cases discovered at test time included, and adds the label to those they have.
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${CMAKE_CURRENT_SOURCE_DIR}/slow_tests.cmake)
add_test(NAME tests.slow_labels
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_slow_labels.sh ${CMAKE_CTEST_COMMAND} ${CMAKE_BINARY_DIR}
                 ${CMAKE_CURRENT_SOURCE_DIR}/slow_tests.cmake ${GBSP_QUAKE_MAPS})
set_tests_properties(tests.slow_labels PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120)
