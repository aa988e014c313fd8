#include "runtime/core/module.h"

#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>
#include <map>
#include <mutex>

namespace aeroblocks {

namespace {

std::filesystem::path module_dir() {
  if (const char* dir = std::getenv("AEROBLOCKS_MODULE_DIR"); dir != nullptr && *dir != '\0') return dir;
  return AEROBLOCKS_MODULE_DIR;
}

}  // namespace

void* find_module_symbol(const std::string& name, const char* symbol, std::string* why_not) {
  static std::mutex mutex;
  static std::map<std::string, void*> handles;  // never closed: entry points stay valid
  std::lock_guard lock(mutex);
  auto it = handles.find(name);
  if (it == handles.end()) {
    const auto path = module_dir() / ("lib" + name + ".so");
    void* handle = nullptr;
    std::string error;
    if (!std::filesystem::exists(path)) {
      error = "module " + path.string() + " does not exist";
    } else {
      // RTLD_LOCAL: the module's libraries (Qt, pagmo) do not leak into the global namespace.
      handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
      if (handle == nullptr) error = dlerror();
    }
    if (handle == nullptr) {
      if (why_not) *why_not = error;
      return nullptr;  // not cached: a later call may find a module built since
    }
    it = handles.emplace(name, handle).first;
  }
  dlerror();
  void* address = dlsym(it->second, symbol);
  if (address == nullptr && why_not) *why_not = "module " + name + " has no entry point " + symbol;
  return address;
}

}  // namespace aeroblocks
