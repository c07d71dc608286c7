#include "proj_context.h"

namespace satstereo::internal {

ProjContext::ProjContext() : ctx_(proj_context_create()) {
  proj_context_set_enable_network(ctx_, 0);
  // PROJ logs to stderr by default; the library never owns the terminal.
  proj_log_level(ctx_, PJ_LOG_NONE);
}

ProjContext::~ProjContext() { proj_context_destroy(ctx_); }

std::string ProjContext::LastError() const {
  const int errno_value = proj_context_errno(ctx_);
  if (errno_value == 0) return "";
  const char* text = proj_context_errno_string(ctx_, errno_value);
  return text != nullptr ? text : "unknown PROJ error";
}

}  // namespace satstereo::internal
