#pragma once

// Returning freed memory to the system between the phases of a stage. glibc keeps the pages of freed
// blocks (its mmap threshold rises with the largest block freed), so a phase that frees many
// mid-sized buffers leaves a heap the next phase does not reuse, and the process's resident memory
// grows with the work done rather than with what it holds.

namespace satstereo {

// Gives the free pages of the heap back to the system (malloc_trim); a no-op off glibc. Costs a walk
// of the heap: call it between phases, not per allocation.
void ReleaseFreeMemory();

}  // namespace satstereo
