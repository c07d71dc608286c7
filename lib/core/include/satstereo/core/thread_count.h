#pragma once

// How many threads a request may start. OpenMP runtimes do not refuse absurd counts: libgomp hangs
// with 30000 threads and crashes with 100000, and no run gains from more threads than a few per
// hardware thread.

#include <string>

namespace satstereo {

// The most threads satstereo starts: 4 per hardware thread, and at least 64.
int MaxThreadCount();

// `requested` (> 0), or all the hardware threads for 0, capped at MaxThreadCount(); when capped,
// *note (if given) says so, naming the request.
int UsableThreadCount(int requested, std::string* note = nullptr);

}  // namespace satstereo
