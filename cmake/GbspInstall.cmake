# Install rules and the CMake package (find_package(gbsp)) and pkg-config files.
#
#   bin/bspc, bin/bspinfo                   the tools
#   lib/libgbsp_*.a                         every library target under lib/
#   include/gbsp/...                        the headers, keeping the lib/gbsp/ layout (formats/ as gbsp/formats/):
#                                           #include <gbsp/bsp/tree.h>, <gbsp/gbspfile/gbsp_format.h>
#   lib/cmake/gbsp/gbspConfig.cmake, gbspConfigVersion.cmake
#   lib/cmake/gbsp/gbspReaderTargets.cmake  component "reader": gbsp::reader
#   lib/cmake/gbsp/gbspCompilerTargets.cmake
#                                           component "compiler": gbsp::core, gbsp::formats, ...
#                                           and gbsp::gbsp (all of them)
#   lib/pkgconfig/gbsp.pc                   everything, for non-CMake builds
#   lib/pkgconfig/gbsp-reader.pc            the reader alone
#   share/man/man1/bspc.1, bspinfo.1
#
# The library parts are collected from the lib/ folder, so a new part with its own
# CMakeLists.txt is installed and exported (in the compiler component) without touching this
# file. The reader component is the targets in GBSP_READER_TARGETS: a program that only reads
# .gbsp files asks for it (find_package(gbsp COMPONENTS reader)), and the package then looks
# for the reader's dependencies only (zlib), never CGAL, TBB, OpenMesh, draco or
# nlohmann-json (tests/pipeline/install_reader.sh).
include(CMakePackageConfigHelpers)

function(gbsp_collect_libraries dir out)
  get_property(targets DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
  set(found "")
  foreach(target ${targets})
    get_target_property(type ${target} TYPE)
    if(type STREQUAL "STATIC_LIBRARY" OR type STREQUAL "SHARED_LIBRARY" OR type STREQUAL "INTERFACE_LIBRARY")
      list(APPEND found ${target})
    endif()
  endforeach()
  get_property(subdirs DIRECTORY ${dir} PROPERTY SUBDIRECTORIES)
  foreach(sub ${subdirs})
    gbsp_collect_libraries(${sub} more)
    list(APPEND found ${more})
  endforeach()
  set(${out} ${found} PARENT_SCOPE)
endfunction()

gbsp_collect_libraries(${PROJECT_SOURCE_DIR}/lib GBSP_EXPORTED_LIBRARIES)
# The input readers (formats/) are part of the compiler component.
gbsp_collect_libraries(${PROJECT_SOURCE_DIR}/formats GBSP_FORMAT_LIBRARIES)
list(APPEND GBSP_EXPORTED_LIBRARIES ${GBSP_FORMAT_LIBRARIES})

# Each exported target is also known by its short name in the gbsp:: namespace
# (gbsp_core → gbsp::core). Include directories given as plain source paths (without a
# BUILD_INTERFACE wrapper) are wrapped here, so they do not leak into the installed package.
foreach(target ${GBSP_EXPORTED_LIBRARIES})
  string(REGEX REPLACE "^gbsp_" "" short ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${short})
  get_target_property(includes ${target} INTERFACE_INCLUDE_DIRECTORIES)
  if(includes)
    set(fixed "")
    set(changed FALSE)
    foreach(entry ${includes})
      if(NOT entry MATCHES "^\\$<" AND (entry MATCHES "^${PROJECT_SOURCE_DIR}" OR entry MATCHES "^${PROJECT_BINARY_DIR}"))
        list(APPEND fixed "$<BUILD_INTERFACE:${entry}>" "$<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>")
        set(changed TRUE)
      else()
        list(APPEND fixed "${entry}")
      endif()
    endforeach()
    if(changed)
      list(REMOVE_DUPLICATES fixed)
      set_target_properties(${target} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${fixed}")
    endif()
  endif()
endforeach()

# The components: the reader, and the compiler (every other part; it links the reader).
set(GBSP_READER_TARGETS gbsp_reader)
set(GBSP_COMPILER_TARGETS ${GBSP_EXPORTED_LIBRARIES})
list(REMOVE_ITEM GBSP_COMPILER_TARGETS ${GBSP_READER_TARGETS})
# The reader's export cannot name a compiler target: say so here rather than at install.
foreach(target ${GBSP_READER_TARGETS})
  get_target_property(linked ${target} INTERFACE_LINK_LIBRARIES)
  foreach(entry ${linked})
    string(REGEX REPLACE "^\\$<LINK_ONLY:(.*)>$" "\\1" entry "${entry}")
    if(entry IN_LIST GBSP_COMPILER_TARGETS)
      message(FATAL_ERROR "${target} (component reader) links ${entry} (component compiler)")
    endif()
  endforeach()
endforeach()

set(GBSP_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/gbsp)
foreach(component Reader Compiler)
  string(TOUPPER ${component} upper)
  install(TARGETS ${GBSP_${upper}_TARGETS} EXPORT gbsp${component}Targets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
          RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
          INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(EXPORT gbsp${component}Targets NAMESPACE gbsp:: DESTINATION ${GBSP_CMAKE_DIR})
endforeach()
# Every header under one prefix: a consumer's include path gets include/, never generic
# roots such as geom/ or io/.
install(DIRECTORY ${PROJECT_SOURCE_DIR}/lib/gbsp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
        FILES_MATCHING PATTERN "*.h" PATTERN "*.hpp")
# The readers' headers under the same prefix: <gbsp/formats/map_input.h>, <gbsp/formats/obj/...>.
install(DIRECTORY ${PROJECT_SOURCE_DIR}/formats/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/gbsp/formats
        FILES_MATCHING PATTERN "*.h" PATTERN "*.hpp")

# The gbsp:: names of a list of targets, space-separated.
function(gbsp_export_names targets out)
  set(names "")
  foreach(target ${targets})
    get_target_property(name ${target} EXPORT_NAME)
    list(APPEND names ${name})
  endforeach()
  list(JOIN names " " names)
  set(${out} "${names}" PARENT_SCOPE)
endfunction()
gbsp_export_names("${GBSP_READER_TARGETS}" GBSP_READER_EXPORT_NAMES)
gbsp_export_names("${GBSP_COMPILER_TARGETS}" GBSP_COMPILER_EXPORT_NAMES)

# What the installed targets link to, found again by the package: for each component only
# the packages its own targets name in their link interfaces (a part may bring OpenMesh,
# CGAL, draco...). The names are read from the properties, because imported targets are
# visible only in the folder that found them.
function(gbsp_linked targets out)
  set(all "")
  foreach(target ${targets})
    get_target_property(linked ${target} INTERFACE_LINK_LIBRARIES)
    if(linked)
      string(APPEND all ";${linked}")
    endif()
  endforeach()
  set(${out} "${all}" PARENT_SCOPE)
endfunction()
function(gbsp_package_dependencies linked out)
  set(calls "")
  foreach(dependency "TBB::|TBB" "nlohmann_json::|nlohmann_json 3" "OpenMesh|OpenMesh CONFIG" "CGAL::|CGAL"
                     "draco::|draco CONFIG" "fmt::|fmt" "ZLIB::|ZLIB")
    string(REPLACE "|" ";" parts "${dependency}")
    list(GET parts 0 pattern)
    list(GET parts 1 call)
    string(FIND "${linked}" "${pattern}" at)
    if(NOT at EQUAL -1)
      string(APPEND calls "  find_dependency(${call})\n")
    endif()
  endforeach()
  set(${out} "${calls}" PARENT_SCOPE)
endfunction()
gbsp_linked("${GBSP_READER_TARGETS}" GBSP_READER_LINKED)
gbsp_linked("${GBSP_COMPILER_TARGETS}" GBSP_COMPILER_LINKED)
gbsp_package_dependencies("${GBSP_READER_LINKED}" GBSP_READER_DEPENDENCIES)
gbsp_package_dependencies("${GBSP_COMPILER_LINKED}" GBSP_COMPILER_DEPENDENCIES)
configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/gbspConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/gbspConfig.cmake INSTALL_DESTINATION ${GBSP_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/gbspConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/gbspConfig.cmake ${PROJECT_BINARY_DIR}/gbspConfigVersion.cmake
        DESTINATION ${GBSP_CMAKE_DIR})

# pkg-config: the static libraries (in a link group, so their order does not matter), the
# pkg-config names of their dependencies and the system libraries they need, read from the
# link interfaces of `targets`. The .pc file finds the prefix from its own place, so
# `cmake --install --prefix P` works.
string(REGEX MATCHALL "[^/]+" pc_parts "${CMAKE_INSTALL_LIBDIR}/pkgconfig")
set(GBSP_PC_PREFIX "\${pcfiledir}")
foreach(part ${pc_parts})
  string(APPEND GBSP_PC_PREFIX "/..")
endforeach()
function(gbsp_pkg_config file name description targets)
  gbsp_linked("${targets}" linked)
  set(libs "")
  foreach(target ${targets})
    get_target_property(type ${target} TYPE)
    if(NOT type STREQUAL "INTERFACE_LIBRARY")
      string(APPEND libs " -l${target}")
    endif()
  endforeach()
  set(requires "")
  set(system "")
  foreach(dependency "TBB::|tbb|" "draco::|draco|" "ZLIB::|zlib|" "OpenMeshCore||-lOpenMeshCore"
                     "CGAL::||-lgmpxx -lmpfr -lgmp")
    string(REPLACE "|" ";" parts "${dependency}")
    list(GET parts 0 pattern)
    list(GET parts 1 package)
    list(GET parts 2 flags)
    string(FIND "${linked}" "${pattern}" at)
    if(NOT at EQUAL -1)
      if(package)
        string(APPEND requires " ${package}")
      else()
        string(APPEND libs " ${flags}")
      endif()
    endif()
  endforeach()
  if(CMAKE_DL_LIBS AND "${linked}" MATCHES "(^|;|:)${CMAKE_DL_LIBS}(>|;|$)")
    string(APPEND system " -l${CMAKE_DL_LIBS}")
  endif()
  # TBB's threads, for a static link (pkg-config --static).
  set(GBSP_PC_LIBS_PRIVATE "")
  string(FIND "${linked}" "TBB::" at)
  if(NOT at EQUAL -1)
    set(GBSP_PC_LIBS_PRIVATE "Libs.private: -lpthread")
  endif()
  string(STRIP "${requires}" GBSP_PC_REQUIRES)
  set(GBSP_PC_NAME "${name}")
  set(GBSP_PC_DESCRIPTION "${description}")
  set(GBSP_PC_LIBS "-Wl,--start-group${libs} -Wl,--end-group${system}")
  configure_file(${CMAKE_CURRENT_FUNCTION_LIST_DIR}/gbsp.pc.in ${PROJECT_BINARY_DIR}/${file} @ONLY)
  install(FILES ${PROJECT_BINARY_DIR}/${file} DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
endfunction()
gbsp_pkg_config(gbsp.pc gbsp "${PROJECT_DESCRIPTION}" "${GBSP_EXPORTED_LIBRARIES}")
gbsp_pkg_config(gbsp-reader.pc gbsp-reader "Reading compiled .gbsp maps and querying them (the gbsp reader)"
                "${GBSP_READER_TARGETS}")

# The documentation the man pages point to.
install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs/ DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/gbsp)
install(FILES ${PROJECT_SOURCE_DIR}/man/bspc.1 ${PROJECT_SOURCE_DIR}/man/bspinfo.1
        DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
