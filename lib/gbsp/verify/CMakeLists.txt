# The exact oracle (docs/verify.md).
# CGAL: exact rational arithmetic of the stored doubles (CGAL::Gmpq over GMP) for the
# predicates the float filter cannot decide. Only exact.cpp includes CGAL headers, because
# they are slow to compile.
find_package(CGAL REQUIRED)

add_library(gbsp_verify verify.cpp report.cpp exact.cpp space_check.cpp box_check.cpp hidden_check.cpp vis_check.cpp)
add_library(gbsp::verify ALIAS gbsp_verify)
target_link_libraries(gbsp_verify PUBLIC gbsp_core gbsp_vis PRIVATE CGAL::CGAL)
