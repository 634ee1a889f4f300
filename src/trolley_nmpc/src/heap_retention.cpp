/// Keeping freed heap memory in the process across NMPC cycles (linear_solver_stats.h:
/// setHeapRetention explains why).

#include "trolley_nmpc/linear_solver_stats.h"

#include <atomic>
#include <mutex>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace trolley_nmpc
{
namespace
{
std::atomic<bool>& heapRetention()
{
  static std::atomic<bool> enabled{ true };
  return enabled;
}
}  // namespace

void setHeapRetention(bool enabled)
{
  heapRetention() = enabled;
}

void applyHeapRetention()
{
  static std::once_flag once;
  if (!heapRetention().load())
    return;
  std::call_once(once, [] {
#if defined(__GLIBC__)
    constexpr int kMiB = 1 << 20;
    mallopt(M_TRIM_THRESHOLD, 1024 * kMiB);  // never hand the top of the heap back between cycles
    mallopt(M_TOP_PAD, 16 * kMiB);           // grow the heap in large steps
    mallopt(M_MMAP_THRESHOLD, 32 * kMiB);    // MUMPS' workspace from the heap, not a fresh mmap each time
#endif
  });
}
}  // namespace trolley_nmpc
