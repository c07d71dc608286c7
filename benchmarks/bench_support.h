#pragma once

#include <string>

namespace satstereo::bench {

// ../shared/data beside the repository, or $SATSTEREO_DATA_DIR; empty when the file is absent.
std::string DataPath(const std::string& relative);

}  // namespace satstereo::bench
