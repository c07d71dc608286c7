#pragma once

// The threads a run may use. The kernels are OpenMP's; OpenCV (SIFT, WLS, remaps) keeps its own pool
// (TBB here), which left alone takes every core whatever --threads says.

namespace satstereo {

// Sets OpenMP's and OpenCV's thread counts to `requested` (capped by UsableThreadCount, with a
// warning); requested <= 0 leaves both as they are.
void UseThreads(int requested);

}  // namespace satstereo
