# Golden files: maps/ is built by its Makefile and the statistics (text, JSON) of every map
# and the canonical bytes of a few are compared with the files in this folder.
# Regenerate after an intended change, then review the diff:
#   GBSP_REGENERATE_GOLDENS=1 ctest -R golden        or        cmake --build B --target regenerate-goldens
find_program(GBSP_MAKE NAMES make gmake)
if(NOT GBSP_MAKE)
  message(WARNING "make not found: the golden test (which builds maps/ with its Makefile) is skipped")
  return()
endif()
add_test(NAME golden.maps
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_goldens.sh $<TARGET_FILE:bspc> $<TARGET_FILE:bspinfo>
                 ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/maps)
add_custom_target(regenerate-goldens
  COMMAND ${CMAKE_COMMAND} -E env GBSP_REGENERATE_GOLDENS=1
          bash ${CMAKE_CURRENT_SOURCE_DIR}/check_goldens.sh $<TARGET_FILE:bspc> $<TARGET_FILE:bspinfo>
               ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/maps
  DEPENDS bspc bspinfo
  COMMENT "Writing the golden files in tests/golden/"
  VERBATIM)
