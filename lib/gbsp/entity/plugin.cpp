// dlopen-based plugin loading (POSIX).
#include "gbsp/entity/plugin.h"

#include <dlfcn.h>
#include <link.h>
#include <sys/stat.h>

#include <climits>
#include <cstdint>
#include <cstring>
#include <stdexcept>

#include "gbsp/io/file_io.h"
#include "gbsp/model/diagnostics.h"

namespace gbsp::entity {
namespace {

std::string text(const char* s) { return s ? std::string(s) : std::string(); }

bool fileExists(const std::string& path) {
  struct stat info {};
  return ::stat(path.c_str(), &info) == 0 && S_ISREG(info.st_mode);
}

}  // namespace

void checkPluginDescriptor(const PluginDescriptor& plugin, const std::string& file, const std::string& place) {
  const auto fail = [&](const std::string& where, const std::string& message) {
    throwInputError(file, 0, place + where, message);
  };
  const auto checkVersion = [&](uint32_t v, const std::string& where) {
    if (v < kMinVersion || v > kMaxVersion) {
      fail(where, "version " + std::to_string(v) + " is out of range [" + std::to_string(kMinVersion) + ", " +
                      std::to_string(kMaxVersion) + "]");
    }
  };
  if (plugin.title.empty()) fail("/title", "the plugin title is empty");
  checkVersion(plugin.version, "/version");
  for (size_t i = 0; i < plugin.classes.size(); ++i) {
    const ClassDescriptor& c = plugin.classes[i];
    const std::string where = "/classes/" + std::to_string(i);
    if (c.className.empty()) fail(where + "/class_name", "the class name is empty");
    if (!superClassName(c.superClass))
      fail(where + "/super_class", "unknown super class id " + std::to_string(c.superClass));
    checkVersion(c.version, where + "/version");
  }
}

void requirePluginFile(const std::string& path) {
  struct stat info {};
  if (::stat(path.c_str(), &info) != 0) {
    throw Error(ErrorKind::Io, Diagnostic{Severity::Error, path, 0, "", "no such plugin file"});
  }
  if (!S_ISREG(info.st_mode)) {
    throw Error(ErrorKind::Io,
                Diagnostic{Severity::Error, path, 0, "",
                           "is " + fileKindName(info.st_mode) + ", not a plugin file (a shared library)"});
  }
}

namespace {

// dlopen with RTLD_LOCAL so two plugins' symbols never mix; the caller closes the handle.
void* openLibrary(const std::string& path, const GbspPluginInfo*& info) {
  requirePluginFile(path);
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
  // A data symbol of that name would be "called" and crash: only a function is called.
  Dl_info where{};
  void* entrySymbolAddress = nullptr;
  const bool found = ::dladdr1(symbol, &where, &entrySymbolAddress, RTLD_DL_SYMENT) != 0 && entrySymbolAddress;
  const auto* entrySymbol = static_cast<const ElfW(Sym)*>(entrySymbolAddress);
  const unsigned symbolType = found ? ELF64_ST_TYPE(entrySymbol->st_info) : unsigned(STT_FUNC);
  if (symbolType != STT_FUNC && symbolType != STT_GNU_IFUNC) {
    ::dlclose(handle);
    throwInputError(
        path, 0, "",
        std::string("not a gbsp plugin: '") + GBSP_PLUGIN_ENTRY_NAME + "' is a data symbol, not a function");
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

PluginInfoData pluginInfoData(const GbspPluginInfo& info) {
  PluginInfoData data;
  data.abiVersion = info.abi_version;
  data.title = text(info.title);
  data.description = text(info.description);
  data.copyright = text(info.copyright);
  data.version = info.version;
  data.packageName = text(info.package_name);
  data.classCount = info.class_count;
  if (info.class_count < 0 || info.class_count > 65535 || !info.classes) return data;
  for (int32_t i = 0; i < info.class_count; ++i) {
    const GbspClassInfo& c = info.classes[i];
    data.classes.push_back({text(c.class_name), text(c.title), text(c.description), c.super_class_id, c.version});
  }
  return data;
}

namespace {

void putField(std::string& out, const char* key, const std::string& value) {
  out += key;
  out += ' ';
  out += std::to_string(value.size());
  out += '\n';
  out += value;
  out += '\n';
}

// Reads one field written by putField; false when the text does not hold one named `key`.
bool getField(std::string_view& text, const char* key, std::string& value) {
  const size_t newline = text.find('\n');
  if (newline == std::string_view::npos) return false;
  const std::string_view head = text.substr(0, newline);
  const size_t space = head.find(' ');
  if (space == std::string_view::npos || head.substr(0, space) != key) return false;
  const std::string_view digits = head.substr(space + 1);
  if (digits.empty() || digits.size() > 9) return false;
  size_t length = 0;
  for (char c : digits) {
    if (c < '0' || c > '9') return false;
    length = length * 10 + size_t(c - '0');
  }
  text.remove_prefix(newline + 1);
  if (text.size() < length + 1 || text[length] != '\n') return false;
  value = std::string(text.substr(0, length));
  text.remove_prefix(length + 1);
  return true;
}

bool getInt(std::string_view& text, const char* key, int64_t low, int64_t high, int64_t& value) {
  std::string field;
  if (!getField(text, key, field) || field.empty() || field.size() > 11) return false;
  size_t used = 0;
  try {
    value = std::stoll(field, &used);
  } catch (const std::exception&) {
    return false;
  }
  return used == field.size() && value >= low && value <= high;
}

// The first invalid UTF-8 sequence's byte offset, or npos (overlong forms, surrogates and
// code points beyond U+10FFFF are invalid too).
size_t invalidUtf8At(const std::string& s) {
  size_t i = 0;
  while (i < s.size()) {
    const auto byte = [&](size_t k) { return static_cast<unsigned char>(s[k]); };
    const unsigned char c = byte(i);
    size_t length = 0;
    uint32_t code = 0;
    if (c < 0x80) {
      ++i;
      continue;
    } else if ((c & 0xE0) == 0xC0) {
      length = 2, code = c & 0x1F;
    } else if ((c & 0xF0) == 0xE0) {
      length = 3, code = c & 0x0F;
    } else if ((c & 0xF8) == 0xF0) {
      length = 4, code = c & 0x07;
    } else {
      return i;
    }
    if (i + length > s.size()) return i;
    for (size_t k = 1; k < length; ++k) {
      if ((byte(i + k) & 0xC0) != 0x80) return i;
      code = (code << 6) | (byte(i + k) & 0x3F);
    }
    static constexpr uint32_t kSmallest[5] = {0, 0, 0x80, 0x800, 0x10000};
    if (code < kSmallest[length] || code > 0x10FFFF || (code >= 0xD800 && code <= 0xDFFF)) return i;
    i += length;
  }
  return std::string::npos;
}

}  // namespace

std::string encodePluginInfoData(const PluginInfoData& data) {
  std::string out = "gbsp-plugin-info 1\n";
  putField(out, "abi_version", std::to_string(data.abiVersion));
  putField(out, "title", data.title);
  putField(out, "description", data.description);
  putField(out, "copyright", data.copyright);
  putField(out, "version", std::to_string(data.version));
  putField(out, "package_name", data.packageName);
  putField(out, "class_count", std::to_string(data.classCount));
  putField(out, "classes", std::to_string(data.classes.size()));
  for (const PluginInfoData::Class& c : data.classes) {
    putField(out, "class_name", c.className);
    putField(out, "title", c.title);
    putField(out, "description", c.description);
    putField(out, "super_class_id", std::to_string(c.superClassId));
    putField(out, "version", std::to_string(c.version));
  }
  out += "end\n";
  return out;
}

bool decodePluginInfoData(std::string_view text, PluginInfoData& data, std::string& problem) {
  data = PluginInfoData{};
  problem = "malformed descriptor data";
  constexpr std::string_view magic = "gbsp-plugin-info 1\n";
  if (text.substr(0, magic.size()) != magic) return false;
  text.remove_prefix(magic.size());
  int64_t abi = 0, version = 0, classCount = 0, classes = 0;
  constexpr int64_t kInt32Min = INT32_MIN, kInt32Max = INT32_MAX;
  if (!getInt(text, "abi_version", 0, UINT32_MAX, abi) || !getField(text, "title", data.title) ||
      !getField(text, "description", data.description) || !getField(text, "copyright", data.copyright) ||
      !getInt(text, "version", kInt32Min, kInt32Max, version) || !getField(text, "package_name", data.packageName) ||
      !getInt(text, "class_count", kInt32Min, kInt32Max, classCount) || !getInt(text, "classes", 0, 65535, classes)) {
    return false;
  }
  data.abiVersion = static_cast<uint32_t>(abi);
  data.version = static_cast<int32_t>(version);
  data.classCount = static_cast<int32_t>(classCount);
  for (int64_t i = 0; i < classes; ++i) {
    PluginInfoData::Class c;
    int64_t superClass = 0, classVersion = 0;
    if (!getField(text, "class_name", c.className) || !getField(text, "title", c.title) ||
        !getField(text, "description", c.description) ||
        !getInt(text, "super_class_id", kInt32Min, kInt32Max, superClass) ||
        !getInt(text, "version", kInt32Min, kInt32Max, classVersion)) {
      return false;
    }
    c.superClassId = static_cast<int32_t>(superClass);
    c.version = static_cast<int32_t>(classVersion);
    data.classes.push_back(std::move(c));
  }
  if (text != "end\n") return false;
  problem.clear();
  return true;
}

PluginDescriptor describePlugin(const GbspPluginInfo& info, const std::string& path) {
  return describePlugin(pluginInfoData(info), path);
}

PluginDescriptor describePlugin(const PluginInfoData& info, const std::string& path) {
  if (info.abiVersion != GBSP_PLUGIN_ABI_VERSION) {
    throwInputError(path, 0, "",
                    "plugin ABI version " + std::to_string(info.abiVersion) + " (this program uses " +
                        std::to_string(GBSP_PLUGIN_ABI_VERSION) + ")");
  }
  if (info.classCount < 0 || info.classCount > 65535 || size_t(info.classCount) != info.classes.size()) {
    throwInputError(path, 0, "", "bad class count " + std::to_string(info.classCount));
  }
  const auto version = [&](int32_t v, const std::string& where) {
    if (v < kMinVersion || v > kMaxVersion) {
      throwInputError(path, 0, where,
                      "version " + std::to_string(v) + " is out of range [" + std::to_string(kMinVersion) + ", " +
                          std::to_string(kMaxVersion) + "]");
    }
    return static_cast<uint32_t>(v);
  };
  // Every string is UTF-8 (gbsp_plugin_abi.h): the lump and bspinfo --entities keep it as is.
  const auto utf8 = [&](const std::string& value, const std::string& where) {
    const size_t bad = invalidUtf8At(value);
    if (bad != std::string::npos) {
      throwInputError(path, 0, where, "the string is not valid UTF-8 (byte " + std::to_string(bad) + ")");
    }
    return value;
  };
  PluginDescriptor plugin;
  plugin.title = utf8(info.title, "/title");
  plugin.description = utf8(info.description, "/description");
  plugin.copyright = utf8(info.copyright, "/copyright");
  plugin.version = version(info.version, "/version");
  plugin.package = utf8(info.packageName, "/package_name");
  plugin.library = libraryNameOf(path);
  for (size_t i = 0; i < info.classes.size(); ++i) {
    const PluginInfoData::Class& c = info.classes[i];
    const std::string where = "/classes/" + std::to_string(i);
    ClassDescriptor descriptor;
    descriptor.className = utf8(c.className, where + "/class_name");
    if (c.superClassId < 1 || static_cast<uint32_t>(c.superClassId) > kSuperClassCount) {
      throwInputError(path, 0, where + "/super_class", "unknown super class id " + std::to_string(c.superClassId));
    }
    descriptor.superClass = static_cast<uint32_t>(c.superClassId);
    descriptor.title = utf8(c.title, where + "/title");
    descriptor.description = utf8(c.description, where + "/description");
    descriptor.version = version(c.version, where + "/version");
    plugin.classes.push_back(std::move(descriptor));
  }
  checkPluginDescriptor(plugin, path, "");
  return plugin;
}

PluginInfoData readPluginInfoData(const std::string& path) {
  const GbspPluginInfo* info = nullptr;
  void* handle = openLibrary(path, info);
  PluginInfoData data = pluginInfoData(*info);
  ::dlclose(handle);
  return data;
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
