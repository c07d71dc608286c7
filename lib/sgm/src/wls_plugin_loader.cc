#include "wls_plugin_loader.h"

#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <string>
#include <vector>

#include "satstereo/core/error.h"

namespace satstereo::internal {

namespace {

namespace fs = std::filesystem;

std::string loaded_path;  // set once, under WlsPlugin's call_once

std::vector<std::string> Candidates() {
  std::vector<std::string> paths;
  // The user's choice is the only place looked at.
  if (const char* env = std::getenv("SATSTEREO_WLS_PLUGIN"); env != nullptr && *env != '\0') return {env};
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&WlsPlugin), &info) != 0 && info.dli_fname != nullptr) {
    const fs::path module_dir = fs::absolute(info.dli_fname).parent_path();
    paths.push_back((module_dir / SATSTEREO_WLS_PLUGIN_FROM_BINDIR).lexically_normal().string());
    paths.push_back((module_dir / SATSTEREO_WLS_PLUGIN_FROM_LIBDIR).lexically_normal().string());
    paths.push_back((module_dir / SATSTEREO_WLS_PLUGIN_FROM_PYTHON).lexically_normal().string());
  }
  paths.push_back(SATSTEREO_WLS_PLUGIN_INSTALLED);
  paths.push_back(SATSTEREO_WLS_PLUGIN_BUILT);
  return paths;
}

}  // namespace

const std::string& WlsPluginPath() { return loaded_path; }

WlsPluginFunction WlsPlugin() {
  static std::once_flag once;
  static WlsPluginFunction function = nullptr;
  static std::string failure;
  std::call_once(once, [] {
    std::string tried;
    for (const std::string& path : Candidates()) {
      std::error_code ec;
      if (!fs::exists(path, ec)) {
        tried += "\n  " + path + " (absent)";
        continue;
      }
      void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);  // kept loaded for the process
      if (handle == nullptr) {
        const char* why = dlerror();
        tried += "\n  " + path + " (" + (why ? why : "dlopen failed") + ")";
        continue;
      }
      if (void* symbol = dlsym(handle, kWlsPluginSymbol)) {
        function = reinterpret_cast<WlsPluginFunction>(symbol);
        loaded_path = path;
        return;
      }
      tried += "\n  " + path + " (no " + kWlsPluginSymbol + ")";
    }
    failure = "WLS: cannot load its OpenCV ximgproc plug-in, libsatstereo_wls.so; tried:" + tried +
              "\n(set SATSTEREO_WLS_PLUGIN to its path)";
  });
  if (function == nullptr) throw Error(ErrorCategory::kIo, failure);
  return function;
}

}  // namespace satstereo::internal
