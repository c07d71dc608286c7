#pragma once

#include <proj.h>

#include <string>

#include "satstereo/core/non_copyable.h"

namespace satstereo::internal {

// A PROJ context owned by one object (PROJ contexts are not thread-safe), with network access off
// (no grid is ever downloaded behind the user's back) and PROJ's errors turned into messages.
class ProjContext : NonCopyable {
 public:
  ProjContext();
  ~ProjContext();
  PJ_CONTEXT* get() const { return ctx_; }
  // The text of the context's last error ("" when none).
  std::string LastError() const;

 private:
  PJ_CONTEXT* ctx_;
};

// Owns a PJ*.
struct PjDeleter {
  void operator()(PJ* pj) const { proj_destroy(pj); }
};

}  // namespace satstereo::internal
