// The one translation unit that compiles tinygltf's implementation (configured in
// tinygltf_config.h: no image codecs, no built-in file access). Its writer, never called
// here, still names std::ofstream.
#include <fstream>
#define TINYGLTF_IMPLEMENTATION
#include "gbsp/formats/gltf/tinygltf_config.h"
