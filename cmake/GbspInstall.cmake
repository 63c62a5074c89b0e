# Install rules and the CMake package (find_package(gbsp)) and pkg-config file.
#
#   bin/bspc, bin/bspinfo                   the tools
#   lib/libgbsp_*.a                         every library target under lib/
#   include/gbsp/...                        the headers, keeping the lib/gbsp/ layout:
#                                           #include <gbsp/bsp/tree.h>, <gbsp/format/gbsp_format.h>
#   lib/cmake/gbsp/gbsp{Config,ConfigVersion,Targets}.cmake
#                                           imported targets gbsp::core, gbsp::formats, ...
#                                           and gbsp::gbsp (all of them)
#   lib/pkgconfig/gbsp.pc                   for non-CMake builds
#   share/man/man1/bspc.1, bspinfo.1
#
# The library parts are collected from the lib/ folder, so a new part with its
# own CMakeLists.txt is installed and exported without touching this file.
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

install(TARGETS ${GBSP_EXPORTED_LIBRARIES} EXPORT gbspTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
# Every header under one prefix: a consumer's include path gets include/, never generic
# roots such as geom/ or io/.
install(DIRECTORY ${PROJECT_SOURCE_DIR}/lib/gbsp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
        FILES_MATCHING PATTERN "*.h" PATTERN "*.hpp")

set(GBSP_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/gbsp)
install(EXPORT gbspTargets NAMESPACE gbsp:: DESTINATION ${GBSP_CMAKE_DIR})

set(GBSP_EXPORT_NAMES "")
foreach(target ${GBSP_EXPORTED_LIBRARIES})
  get_target_property(name ${target} EXPORT_NAME)
  list(APPEND GBSP_EXPORT_NAMES ${name})
endforeach()
list(JOIN GBSP_EXPORT_NAMES " " GBSP_EXPORT_NAMES)

# What the installed targets link to, found again by the package: only the packages the
# exported targets name in their link interfaces (a part may bring OpenMesh, CGAL, draco...).
# The names are read from the properties, because imported targets are visible only in the
# folder that found them.
set(GBSP_LINKED "")
foreach(target ${GBSP_EXPORTED_LIBRARIES})
  get_target_property(linked ${target} INTERFACE_LINK_LIBRARIES)
  if(linked)
    string(APPEND GBSP_LINKED ";${linked}")
  endif()
endforeach()
set(GBSP_PACKAGE_DEPENDENCIES "")
foreach(dependency "TBB::|TBB" "nlohmann_json::|nlohmann_json 3" "OpenMesh|OpenMesh CONFIG" "CGAL::|CGAL"
                   "draco::|draco CONFIG" "fmt::|fmt"
                   "ZLIB::|ZLIB")
  string(REPLACE "|" ";" parts "${dependency}")
  list(GET parts 0 pattern)
  list(GET parts 1 call)
  string(FIND "${GBSP_LINKED}" "${pattern}" at)
  if(NOT at EQUAL -1)
    string(APPEND GBSP_PACKAGE_DEPENDENCIES "find_dependency(${call})\n")
  endif()
endforeach()
configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/gbspConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/gbspConfig.cmake INSTALL_DESTINATION ${GBSP_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/gbspConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/gbspConfig.cmake ${PROJECT_BINARY_DIR}/gbspConfigVersion.cmake
        DESTINATION ${GBSP_CMAKE_DIR})

# pkg-config: the static libraries in a link group (their order then does not matter) and
# the pkg-config names of their dependencies.
set(GBSP_PC_LIBS "")
foreach(target ${GBSP_EXPORTED_LIBRARIES})
  get_target_property(type ${target} TYPE)
  if(NOT type STREQUAL "INTERFACE_LIBRARY")
    string(APPEND GBSP_PC_LIBS " -l${target}")
  endif()
endforeach()
set(GBSP_PC_REQUIRES "tbb")
# The .pc file finds the prefix from its own place, so `cmake --install --prefix P` works.
string(REGEX MATCHALL "[^/]+" pc_parts "${CMAKE_INSTALL_LIBDIR}/pkgconfig")
set(GBSP_PC_PREFIX "\${pcfiledir}")
foreach(part ${pc_parts})
  string(APPEND GBSP_PC_PREFIX "/..")
endforeach()
string(FIND "${GBSP_LINKED}" "OpenMeshCore" at)
if(NOT at EQUAL -1)
  string(APPEND GBSP_PC_LIBS " -lOpenMeshCore")
endif()
string(FIND "${GBSP_LINKED}" "draco::" at)
if(NOT at EQUAL -1)
  string(APPEND GBSP_PC_REQUIRES " draco")
endif()
string(FIND "${GBSP_LINKED}" "ZLIB::" at)
if(NOT at EQUAL -1)
  string(APPEND GBSP_PC_REQUIRES " zlib")
endif()
string(FIND "${GBSP_LINKED}" "CGAL::" at)
if(NOT at EQUAL -1)
  string(APPEND GBSP_PC_LIBS " -lgmpxx -lmpfr -lgmp")
endif()
configure_file(${CMAKE_CURRENT_LIST_DIR}/gbsp.pc.in ${PROJECT_BINARY_DIR}/gbsp.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/gbsp.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

# The documentation the man pages point to.
install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs/ DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/gbsp)
install(FILES ${PROJECT_SOURCE_DIR}/man/bspc.1 ${PROJECT_SOURCE_DIR}/man/bspinfo.1
        DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
