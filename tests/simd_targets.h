#pragma once

// Runs a test body once per Highway target compiled in and supported by this CPU, with the dispatch
// forced to that target, then restores the default dispatch.

#include <hwy/targets.h>

#include <string>

namespace satstereo::test {

template <class Body>
void ForEachSimdTarget(Body&& body) {
  for (const std::int64_t target : hwy::SupportedAndGeneratedTargets()) {
    hwy::SetSupportedTargetsForTest(target);
    body(std::string(hwy::TargetName(target)));
  }
  hwy::SetSupportedTargetsForTest(0);
}

}  // namespace satstereo::test
