#include "satstereo/core/version.h"

namespace satstereo {

const char* LibraryVersion() { return SATSTEREO_VERSION_STRING; }

}  // namespace satstereo
