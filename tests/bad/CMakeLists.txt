# The bad-input corpus (tests/bad/README.md): one ctest test per line of cases.tsv, run by
# run_case.sh against the bspc and bspinfo just built. The table is read at configure time
# and CMake re-reads it when it changes.
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cases.tsv)
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/cases.tsv cases_text)
# One list element per line: protect the list separator first.
string(REPLACE ";" "<semicolon>" cases_text "${cases_text}")
string(REPLACE "\n" ";" case_lines "${cases_text}")
set(line_number 0)
set(seen_names "")
foreach(case_line IN LISTS case_lines)
  math(EXPR line_number "${line_number} + 1")
  if(case_line MATCHES "^#" OR case_line MATCHES "^[ \t\r]*$")
    continue()
  endif()
  if(NOT case_line MATCHES "^([^\t]+)\t(bspc|bspinfo)\t[^\t]*\t[0-9]+\t")
    message(FATAL_ERROR "tests/bad/cases.tsv:${line_number}: expected five tab-separated fields "
                        "(case-file, bspc|bspinfo, extra-args, exit code, stderr fragment)")
  endif()
  set(name "bad.${CMAKE_MATCH_1}")
  if(name IN_LIST seen_names)
    set(name "${name}:${line_number}")
  endif()
  list(APPEND seen_names "${name}")
  add_test(NAME ${name}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_case.sh $<TARGET_FILE:bspc> $<TARGET_FILE:bspinfo>
                   ${CMAKE_CURRENT_SOURCE_DIR}/cases.tsv ${line_number})
  set_tests_properties(${name} PROPERTIES LABELS "bad_input" TIMEOUT 60)
endforeach()

add_test(NAME bad.atomic_output
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/atomic_output_test.sh $<TARGET_FILE:bspc> ${CMAKE_SOURCE_DIR}
                 ${GBSP_QUAKE_MAPS})
set_tests_properties(bad.atomic_output PROPERTIES LABELS "bad_input" TIMEOUT 120)

# Writes tests/bad/gbsp/*.gbsp and the decoder fuzzer's seeds; run by hand after a format
# change: build/tests/bad/make_gbsp_cases tests/bad/gbsp tests/fuzz/corpus/gbsp
add_executable(make_gbsp_cases make_gbsp_cases.cpp)
target_link_libraries(make_gbsp_cases PRIVATE gbsp_compile gbsp_formats)
