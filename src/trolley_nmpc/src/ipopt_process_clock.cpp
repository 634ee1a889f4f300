/// Ipopt's CPU-time clock (IpUtils.hpp: Ipopt::CpuTime, Ipopt::SysTime) for the processes that link
/// trolley_nmpc_core (linear_solver_stats.h: setIpoptCpuClock explains why).

#include <IpUtils.hpp>

#include <dlfcn.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>

#include "trolley_nmpc/linear_solver_stats.h"

namespace
{
using ClockFn = Ipopt::Number (*)();

std::atomic<bool>& useIpoptClock()
{
  static std::atomic<bool> use{ false };
  return use;
}

/// libipopt's own definition (getrusage), for setIpoptCpuClock(true).
ClockFn ipoptDefinition(const char* mangled)
{
  void* f = dlsym(RTLD_NEXT, mangled);
  if (f == nullptr)
  {
    std::fprintf(stderr, "trolley_nmpc: dlsym(RTLD_NEXT, \"%s\") failed: %s\n", mangled, dlerror());
    std::abort();
  }
  return reinterpret_cast<ClockFn>(f);
}

double steadySeconds()
{
  static const auto start = std::chrono::steady_clock::now();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}
}  // namespace

namespace trolley_nmpc
{
void setIpoptCpuClock(bool enabled)
{
  useIpoptClock() = enabled;
}
}  // namespace trolley_nmpc

namespace Ipopt
{
/// Seconds of the steady clock since the first call (a vDSO read, ~0.1 us) instead of getrusage.
Number CpuTime()
{
  if (useIpoptClock().load(std::memory_order_relaxed))
  {
    static const ClockFn f = ipoptDefinition("_ZN5Ipopt7CpuTimeEv");
    return f();
  }
  return steadySeconds();
}

/// Not measured (0): Ipopt only reports it in its timing statistics.
Number SysTime()
{
  if (useIpoptClock().load(std::memory_order_relaxed))
  {
    static const ClockFn f = ipoptDefinition("_ZN5Ipopt7SysTimeEv");
    return f();
  }
  return 0.0;
}
}  // namespace Ipopt
