# The viewer page (bspinfo --html, docs/viewer.md) in headless Chromium, driven over the DevTools
# protocol by tests/browser/chromium.py (Python's standard library only). Skipped without
# Chromium (scripts/setup.sh installs Debian's) and, for the shared levels, without them.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  foreach(set bundled levels)
    add_test(NAME browser.viewer_${set}
             COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/viewer_test.py $<TARGET_FILE:bspc>
                     $<TARGET_FILE:bspinfo> ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/${set} ${set} ${GBSP_QUAKE_MAPS})
    set_tests_properties(browser.viewer_${set} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)
  endforeach()
endif()

# The page's tables and assembly, in-process (zlib: the test inflates the page's data).
find_package(ZLIB REQUIRED)
add_executable(gbsp_viewer_tests viewer_tables_test.cpp)
target_link_libraries(gbsp_viewer_tests PRIVATE gbsp_viz gbsp_compile gbsp_formats ZLIB::ZLIB nlohmann_json::nlohmann_json
                      GTest::gtest GTest::gtest_main)
target_compile_definitions(gbsp_viewer_tests PRIVATE GBSP_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
gtest_discover_tests(gbsp_viewer_tests TEST_PREFIX "browser." DISCOVERY_TIMEOUT 60)
