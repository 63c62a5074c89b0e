# Tests run by ctest. tests/unit/*.cpp form one GoogleTest binary; every subfolder of
# tests/ with a CMakeLists.txt adds its own tests (so areas stay out of each other's way),
# except tests/slow/ (the `slow` label), which the root CMakeLists.txt adds after everything.
find_package(GTest REQUIRED)
include(GoogleTest)

# Where the real Quake levels are (tests skip them when the folder is absent).
set(GBSP_QUAKE_MAPS "${CMAKE_SOURCE_DIR}/../shared/maps/quake" CACHE PATH "folder of the Quake OBJ levels")

file(GLOB GBSP_UNIT_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*.cpp)
add_executable(gbsp_unit_tests ${GBSP_UNIT_TEST_SOURCES})
target_link_libraries(gbsp_unit_tests PRIVATE gbsp_compile gbsp_formats GTest::gtest GTest::gtest_main)
target_compile_definitions(gbsp_unit_tests PRIVATE
  GBSP_SOURCE_DIR="${CMAKE_SOURCE_DIR}" GBSP_QUAKE_MAPS="${GBSP_QUAKE_MAPS}")
gtest_discover_tests(gbsp_unit_tests DISCOVERY_TIMEOUT 60)

file(GLOB GBSP_TEST_AREAS LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(area ${GBSP_TEST_AREAS})
  if(IS_DIRECTORY ${area} AND EXISTS ${area}/CMakeLists.txt AND NOT area MATCHES "/slow$")
    add_subdirectory(${area})
  endif()
endforeach()
