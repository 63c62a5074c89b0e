# glTF 2.0 / GLB input, with KHR_draco_mesh_compression and KHR_mesh_quantization.
# tinygltf (header only, Debian libtinygltf-dev): the glTF document model and buffer loading.
# We compile its implementation ourselves (tinygltf_impl.cpp) without any image decoder
# instead of linking Debian's libtinygltf.so, which is built with stb_image.
find_path(TINYGLTF_INCLUDE_DIR tiny_gltf.h REQUIRED)
# Draco: the decoder for KHR_draco_mesh_compression primitives (the encoder is used only by
# the test-map generator).
find_package(draco CONFIG REQUIRED)

add_library(gbsp_gltf gltf_reader.cpp gltf_draco.cpp gltf_security.cpp tinygltf_impl.cpp)
add_library(gbsp::gltf ALIAS gbsp_gltf)
target_include_directories(gbsp_gltf PUBLIC $<BUILD_INTERFACE:${GBSP_FORMATS_INCLUDE_DIR}>)
target_include_directories(gbsp_gltf SYSTEM PRIVATE ${TINYGLTF_INCLUDE_DIR})
target_link_libraries(gbsp_gltf PUBLIC gbsp_core PRIVATE nlohmann_json::nlohmann_json draco::draco)
# gbsp_formats dispatches .gltf/.glb here (formats/map_input.cpp).
target_link_libraries(gbsp_formats PUBLIC gbsp_gltf)
