# The compile driver (compile.h): every stage of the compiler in order. The context and the
# options table it uses are part of gbsp_core (the build reports progress to the context).
add_library(gbsp_compile compile.cpp models.cpp)
add_library(gbsp::compile ALIAS gbsp_compile)
target_link_libraries(gbsp_compile PUBLIC gbsp_core gbsp_mesh gbsp_entity gbsp_verify gbsp_portals gbsp_vis gbsp_formats
                                    PRIVATE nlohmann_json::nlohmann_json)
