// dlopen-based plugin loading (POSIX).
#include "entity/plugin.h"

#include <dlfcn.h>
#include <sys/stat.h>

#include <cstring>

#include "entity/manifest.h"
#include "map/diagnostics.h"

namespace gbsp::entity {
namespace {

std::string text(const char* s) { return s ? std::string(s) : std::string(); }

bool fileExists(const std::string& path) {
  struct stat info {};
  return ::stat(path.c_str(), &info) == 0 && S_ISREG(info.st_mode);
}

// dlopen with RTLD_LOCAL so two plugins' symbols never mix; the caller closes the handle.
void* openLibrary(const std::string& path, const GbspPluginInfo*& info) {
  if (!fileExists(path)) throw Error(ErrorKind::Io, Diagnostic{Severity::Error, path, 0, "", "no such plugin file"});
  // dlopen searches the library path for names without a slash; a path with one is taken as is.
  const std::string name = path.find('/') == std::string::npos ? "./" + path : path;
  void* handle = ::dlopen(name.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) {
    const char* reason = ::dlerror();
    throwInputError(path, 0, "", std::string("cannot be loaded as a plugin: ") + (reason ? reason : "unknown reason"));
  }
  void* symbol = ::dlsym(handle, GBSP_PLUGIN_ENTRY_NAME);
  if (!symbol) {
    ::dlclose(handle);
    throwInputError(path, 0, "", std::string("not a gbsp plugin: it exports no '") + GBSP_PLUGIN_ENTRY_NAME + "'");
  }
  GbspPluginEntry entry = nullptr;
  static_assert(sizeof entry == sizeof symbol);
  std::memcpy(&entry, &symbol, sizeof entry);
  info = entry();
  if (!info) {
    ::dlclose(handle);
    throwInputError(path, 0, "", std::string(GBSP_PLUGIN_ENTRY_NAME) + " returned no plugin info");
  }
  return handle;
}

}  // namespace

std::string libraryNameOf(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  std::string name = slash == std::string::npos ? path : path.substr(slash + 1);
  if (name.size() > 3 && name.compare(name.size() - 3, 3, ".so") == 0) name.resize(name.size() - 3);
  if (name.size() > 3 && name.compare(0, 3, "lib") == 0) name = name.substr(3);
  return name;
}

PluginDescriptor describePlugin(const GbspPluginInfo& info, const std::string& path) {
  if (info.abi_version != GBSP_PLUGIN_ABI_VERSION) {
    throwInputError(path, 0, "",
                    "plugin ABI version " + std::to_string(info.abi_version) + " (this program uses " +
                        std::to_string(GBSP_PLUGIN_ABI_VERSION) + ")");
  }
  if (info.class_count < 0 || info.class_count > 65535 || (info.class_count > 0 && !info.classes)) {
    throwInputError(path, 0, "", "bad class count " + std::to_string(info.class_count));
  }
  const auto version = [&](int32_t v, const std::string& where) {
    if (v < kMinVersion || v > kMaxVersion) {
      throwInputError(path, 0, where,
                      "version " + std::to_string(v) + " is out of range [" + std::to_string(kMinVersion) + ", " +
                          std::to_string(kMaxVersion) + "]");
    }
    return static_cast<uint32_t>(v);
  };
  PluginDescriptor plugin;
  plugin.title = text(info.title);
  plugin.description = text(info.description);
  plugin.copyright = text(info.copyright);
  plugin.version = version(info.version, "/version");
  plugin.package = text(info.package_name);
  plugin.library = libraryNameOf(path);
  for (int32_t i = 0; i < info.class_count; ++i) {
    const GbspClassInfo& c = info.classes[i];
    const std::string where = "/classes/" + std::to_string(i);
    ClassDescriptor descriptor;
    descriptor.className = text(c.class_name);
    if (c.super_class_id < 1 || static_cast<uint32_t>(c.super_class_id) > kSuperClassCount) {
      throwInputError(path, 0, where + "/super_class", "unknown super class id " + std::to_string(c.super_class_id));
    }
    descriptor.superClass = static_cast<uint32_t>(c.super_class_id);
    descriptor.title = text(c.title);
    descriptor.description = text(c.description);
    descriptor.version = version(c.version, where + "/version");
    plugin.classes.push_back(std::move(descriptor));
  }
  checkPluginDescriptor(plugin, path, "");
  return plugin;
}

PluginDescriptor readPluginLibrary(const std::string& path) {
  const GbspPluginInfo* info = nullptr;
  void* handle = openLibrary(path, info);
  try {
    PluginDescriptor descriptor = describePlugin(*info, path);
    ::dlclose(handle);
    return descriptor;
  } catch (...) {
    ::dlclose(handle);
    throw;
  }
}

ClassInstance& ClassInstance::operator=(ClassInstance&& other) noexcept {
  if (this != &other) {
    if (object_ && info_ && info_->delete_instance) info_->delete_instance(object_);
    info_ = other.info_;
    object_ = other.object_;
    other.object_ = nullptr;
  }
  return *this;
}

ClassInstance::~ClassInstance() {
  if (object_ && info_ && info_->delete_instance) info_->delete_instance(object_);
}

PluginManager::~PluginManager() { unloadAll(); }

void PluginManager::unloadAll() {
  for (auto it = plugins_.rbegin(); it != plugins_.rend(); ++it) ::dlclose(it->handle);
  plugins_.clear();
}

const PluginDescriptor& PluginManager::load(const std::string& path) {
  Loaded loaded;
  loaded.path = path;
  loaded.handle = openLibrary(path, loaded.info);
  try {
    loaded.descriptor = describePlugin(*loaded.info, path);
    for (const ClassDescriptor& c : loaded.descriptor.classes) {
      if (findClass(c.className)) {
        throwInputError(path, 0, "", "class '" + c.className + "' is already provided by another loaded plugin");
      }
    }
  } catch (...) {
    ::dlclose(loaded.handle);
    throw;
  }
  plugins_.push_back(std::move(loaded));
  return plugins_.back().descriptor;
}

size_t PluginManager::loadForMap(const EntityLump& lump, const std::string& folder) {
  size_t count = 0;
  for (const PluginDescriptor& wanted : lump.plugins) {
    if (wanted.library.empty()) continue;
    const std::string base = folder.empty() ? std::string(".") : folder;
    std::string path = base + "/lib" + wanted.library + ".so";
    if (!fileExists(path)) path = base + "/" + wanted.library + ".so";
    if (!fileExists(path)) {
      throw Error(ErrorKind::Io, Diagnostic{Severity::Error, base, 0, "",
                                            "the map's plugin '" + wanted.library + "' is not in this folder (lib" +
                                                wanted.library + ".so)"});
    }
    const PluginDescriptor& got = load(path);
    if (got != wanted) {
      throwInputError(path, 0, "", "the library's descriptors differ from those the map was compiled with");
    }
    ++count;
  }
  return count;
}

const GbspClassInfo* PluginManager::findClass(const std::string& className) const {
  for (const Loaded& p : plugins_) {
    for (int32_t i = 0; i < p.info->class_count; ++i) {
      if (text(p.info->classes[i].class_name) == className) return &p.info->classes[i];
    }
  }
  return nullptr;
}

std::vector<const GbspClassInfo*> PluginManager::classesWithSuperClass(uint32_t superClass) const {
  std::vector<const GbspClassInfo*> out;
  for (const Loaded& p : plugins_) {
    for (int32_t i = 0; i < p.info->class_count; ++i) {
      if (static_cast<uint32_t>(p.info->classes[i].super_class_id) == superClass) out.push_back(&p.info->classes[i]);
    }
  }
  return out;
}

ClassInstance PluginManager::create(const std::string& className) const {
  const GbspClassInfo* info = findClass(className);
  if (!info) throwInputError("", 0, "", "no loaded plugin provides class '" + className + "'");
  if (!info->new_instance) throwInputError("", 0, "", "class '" + className + "' cannot be instantiated");
  void* object = info->new_instance();
  if (!object) throwInputError("", 0, "", "class '" + className + "' returned no instance");
  return ClassInstance(info, object);
}

}  // namespace gbsp::entity
