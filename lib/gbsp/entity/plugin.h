// Loading plugin shared libraries (gbsp_plugin_abi.h) with dlopen: reading their descriptors
// for the compiler, and the seed's PluginManager for a game: load the plugins a map names
// from a folder, find classes by name or super class, create instances.
//
// Only libraries passed in explicitly are loaded; nothing is searched for beyond the folder
// and the library names the caller gives.
#pragma once

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "gbsp/entity/entity_model.h"
#include "gbsp/entity/gbsp_plugin_abi.h"

namespace gbsp::entity {

// "libknights.so" -> "knights"; "dir/foo.so" -> "foo": the name a map records for a library.
std::string libraryNameOf(const std::string& path);

// A plugin's descriptors as plain data, copied out of its C structures. The compiler reads
// them in a separate probe process (tools/common/plugin_probe.h), so that a plugin that
// crashes or hangs costs nothing; the probe sends them as encodePluginInfoData's text.
struct PluginInfoData {
  uint32_t abiVersion = 0;
  std::string title, description, copyright, packageName;
  int32_t version = 0;
  int32_t classCount = 0;  // as the plugin says; `classes` holds them only when it is valid
  struct Class {
    std::string className, title, description;
    int32_t superClassId = 0;
    int32_t version = 0;
  };
  std::vector<Class> classes;
};

// Copies the C structures (NULL strings as ""); the classes only when class_count is in
// [0, 65535] and classes is not NULL.
PluginInfoData pluginInfoData(const GbspPluginInfo& info);

// A byte-exact text form: one "key length\n" line per field followed by that many bytes and
// "\n". decodePluginInfoData returns false (with the reason) for anything malformed.
std::string encodePluginInfoData(const PluginInfoData& data);
bool decodePluginInfoData(std::string_view text, PluginInfoData& data, std::string& problem);

// Checks a plugin descriptor's own fields (versions, super classes, non-empty class names);
// `file` and `place` locate it in errors. describePlugin and the manifest compiler use it.
void checkPluginDescriptor(const PluginDescriptor& plugin, const std::string& file, const std::string& place);

// Converts and checks a plugin's descriptors (abi version, class count, versions, super
// classes, every string valid UTF-8); throws Error(BadInput) naming `path`.
PluginDescriptor describePlugin(const PluginInfoData& info, const std::string& path);
PluginDescriptor describePlugin(const GbspPluginInfo& info, const std::string& path);

// Error(Io) unless `path` is a regular file: "no such plugin file", or what it is instead
// ("is a folder, not a plugin file").
void requirePluginFile(const std::string& path);

// Loads `path` in this process, copies its descriptors unchecked and unloads it; throws like
// readPluginLibrary. The compiler runs it in a probe process (tools/common/plugin_probe.h).
PluginInfoData readPluginInfoData(const std::string& path);

// Loads `path`, reads its descriptors and unloads it. Throws Error(Io) when the file does not
// exist, Error(BadInput) when it is not a loadable plugin of this ABI.
PluginDescriptor readPluginLibrary(const std::string& path);

// A created class instance; deleted through its class's delete_instance.
class ClassInstance {
 public:
  ClassInstance() = default;
  ClassInstance(const GbspClassInfo* info, void* object) : info_(info), object_(object) {}
  ClassInstance(ClassInstance&& other) noexcept : info_(other.info_), object_(other.object_) {
    other.object_ = nullptr;
  }
  ClassInstance& operator=(ClassInstance&& other) noexcept;
  ClassInstance(const ClassInstance&) = delete;
  ClassInstance& operator=(const ClassInstance&) = delete;
  ~ClassInstance();

  void* get() const { return object_; }
  const GbspClassInfo* info() const { return info_; }
  explicit operator bool() const { return object_ != nullptr; }

 private:
  const GbspClassInfo* info_ = nullptr;
  void* object_ = nullptr;
};

class PluginManager {
 public:
  PluginManager() = default;
  PluginManager(const PluginManager&) = delete;
  PluginManager& operator=(const PluginManager&) = delete;
  ~PluginManager();  // unloads every library (instances must be gone by then)

  // Loads one library and keeps it loaded. Throws like readPluginLibrary, and Error(BadInput)
  // when one of its class names is already provided by a loaded plugin.
  const PluginDescriptor& load(const std::string& path);

  // Loads every plugin of `lump` that names a library, from `folder` ("lib<name>.so" or
  // "<name>.so"), and checks that each library's descriptors equal the map's record.
  // Returns how many libraries were loaded.
  size_t loadForMap(const EntityLump& lump, const std::string& folder);

  // The class `className` of a loaded plugin, or nullptr (the seed's getClassInfo).
  const GbspClassInfo* findClass(const std::string& className) const;
  // Every loaded class with super class `superClass`, in load order (sortBySuperClassID).
  std::vector<const GbspClassInfo*> classesWithSuperClass(uint32_t superClass) const;
  // A new instance of `className`; throws Error(BadInput) when no loaded plugin provides it or
  // it cannot be instantiated.
  ClassInstance create(const std::string& className) const;

  struct Loaded {
    std::string path;
    void* handle = nullptr;
    const GbspPluginInfo* info = nullptr;
    PluginDescriptor descriptor;
  };
  const std::vector<Loaded>& plugins() const { return plugins_; }

  // Unloads every library (the seed's freePlugins).
  void unloadAll();

 private:
  std::vector<Loaded> plugins_;
};

}  // namespace gbsp::entity
