// tinygltf as this project uses it, included everywhere it is needed so that every
// translation unit sees the same configuration: JSON and buffers only, no image decoder or
// encoder compiled in, no external images opened, and no built-in file access (the reader
// installs its own file-system callbacks, gltf_reader.cpp).
#pragma once

#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#define TINYGLTF_NO_FS
#define TINYGLTF_NO_INCLUDE_JSON
// nlohmann/json first: tinygltf uses it without including it (TINYGLTF_NO_INCLUDE_JSON).
#include <nlohmann/json.hpp>
// clang-format off
#include <tiny_gltf.h>
// clang-format on
