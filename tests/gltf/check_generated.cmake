# Regenerates the glTF maps and the bad-glTF corpus into WORK_DIR and fails when any file
# differs from the committed one (run maps/gltf/regenerate.sh after changing the generator).
file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR}/maps ${WORK_DIR}/bad)
foreach(args "map;${SOURCE_DIR}/maps/hall.obj;${WORK_DIR}/maps;hall;--external-bin"
             "map;${SOURCE_DIR}/maps/seed_example.obj;${WORK_DIR}/maps;seed_example"
             "bad;${WORK_DIR}/bad")
  execute_process(COMMAND ${GENERATOR} ${args} RESULT_VARIABLE result)
  if(NOT result EQUAL 0)
    message(FATAL_ERROR "gltf_mapgen ${args} failed (${result})")
  endif()
endforeach()
set(stale "")
foreach(pair "maps;maps/gltf" "bad;tests/bad/gltf")
  list(GET pair 0 generated)
  list(GET pair 1 committed)
  file(GLOB files RELATIVE ${WORK_DIR}/${generated} ${WORK_DIR}/${generated}/*)
  foreach(f ${files})
    execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${WORK_DIR}/${generated}/${f} ${SOURCE_DIR}/${committed}/${f}
                    RESULT_VARIABLE different)
    if(different)
      list(APPEND stale ${committed}/${f})
    endif()
  endforeach()
endforeach()
if(stale)
  message(FATAL_ERROR "generated files differ from the committed ones: ${stale}")
endif()
