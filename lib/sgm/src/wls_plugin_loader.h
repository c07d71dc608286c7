#pragma once

#include <string>

#include "wls_plugin.h"

namespace satstereo::internal {

// The plug-in's entry point, loaded on the first call (dlopen): from $SATSTEREO_WLS_PLUGIN alone when set, else beside
// the module holding this code (an installed executable's ../<libdir>/satstereo/, a shared library's
// satstereo/, or the same <libdir>/satstereo/ seen from the installed Python package), else the configured install
// prefix's, else the build tree's. Throws Error(kIo) naming the places tried and the loader's reason when none loads.
WlsPluginFunction WlsPlugin();
// The path WlsPlugin() loaded ("" before it did).
const std::string& WlsPluginPath();

}  // namespace satstereo::internal
