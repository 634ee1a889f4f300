#ifndef TROLLEY_NMPC_LINEAR_SOLVER_STATS_H
#define TROLLEY_NMPC_LINEAR_SOLVER_STATS_H

/// @file linear_solver_stats.h
/// Ipopt's linear solver MUMPS seen from this process: counters of the KKT factorizations, back-solves
/// and symbolic analyses, the time spent in MUMPS (optional), and the cache of the symbolic analysis.
///
/// Ipopt 3.11's MUMPS interface redoes MUMPS' symbolic analysis (JOB = 1: ordering, elimination tree,
/// memory estimate) in every ReOptimizeTNLP, although the KKT structure of the NMPC never changes
/// between cycles (~22 % of a warm-started solve). trolley_nmpc_core therefore defines `dmumps_c`
/// itself (src/mumps_analysis_cache.cpp): libipopt's call binds to it (the core library precedes
/// libdmumps in the lookup order), it forwards every call to MUMPS' own `dmumps_c` and skips a
/// JOB = 1 whose input is identical to the last analysis of the same MUMPS instance (same n, nz,
/// row and column indices, control parameters). The analysis depends only on those inputs (no value-
/// dependent permutation: `mumps_permuting_scaling` 0, `mumps_scaling` 0), so the factorization that
/// follows is the same, bit for bit (tested). A different structure or control parameter is
/// analysed anew; JOB = -1 / -2 (instance created / destroyed) forget the instance.

#include <cstdint>

namespace trolley_nmpc
{

/// Process-wide counts since start (every MUMPS instance of the process).
struct LinearSolverCounters
{
  std::int64_t calls{ 0 };            ///< every dmumps_c call that went through this library
  std::int64_t analyses{ 0 };         ///< JOB = 1 performed by MUMPS
  std::int64_t analyses_reused{ 0 };  ///< JOB = 1 skipped (identical input, analysis kept)
  std::int64_t factorizations{ 0 };   ///< JOB = 2 (numerical LDL^T factorization of the KKT matrix)
  std::int64_t solves{ 0 };           ///< JOB = 3 (back-solves)
  double seconds{ 0.0 };              ///< wall time inside MUMPS, only while timing is on [s]
};

/// Snapshot of the counters (thread-safe).
LinearSolverCounters linearSolverCounters();

/// Keeps the symbolic analysis across solves (default true). False: every JOB = 1 is performed
/// (Ipopt's own behaviour; A/B comparison and tests).
void setAnalysisCache(bool enabled);
bool analysisCacheEnabled();

/// Analyses with a reverse Cuthill-McKee (band) pivot order given to MUMPS (ICNTL(7) = 1) instead of
/// the ordering Ipopt selects (default false; experiment of the README's performance section).
void setBandOrdering(bool enabled);

/// Times every MUMPS call with the steady clock (default false: two clock reads per call, kept out
/// of the measured path of nmpc_bench, which reports the share from a separate pass).
void setLinearSolverTiming(bool enabled);

/// Ipopt 3.11 reads the process CPU time with getrusage (a system call, ~1 us on this machine) at
/// every start and end of its internal timed tasks and in some debug-print arguments that are
/// evaluated even when nothing is printed: ~140 calls per warm-started solve of the NMPC, ~12 % of
/// it, with no option to turn them off (Ipopt >= 3.13 has `timing_statistics`). trolley_nmpc_core
/// defines Ipopt::CpuTime() and Ipopt::SysTime() (IpUtils.hpp; libipopt calls them through its PLT,
/// so the definition of the core library is the one bound): CpuTime returns the steady clock, SysTime 0.
/// Ipopt uses them only for its timing statistics (never printed here) and its own max_cpu_time test,
/// which NmpcSolver disables (the budget is enforced on the wall clock by NmpcTnlp). True: forward to
/// libipopt's getrusage clocks (A/B comparison).
void setIpoptCpuClock(bool enabled);

/// MUMPS allocates its factorization workspace in every JOB = 2 and frees it at the end; with
/// glibc's defaults the freed top of the heap is given back to the kernel (brk) and the next
/// factorization faults the same pages in again: ~4 brk calls and ~17 page faults per warm-started
/// solve (nmpc_bench: 7.5 k page faults per run against 1.7 k), ~8 % of its CPU time. With retention
/// on (the default) the first NmpcSolver of the process sets glibc's trim threshold to 1 GiB, its
/// top pad to 16 MiB and its mmap threshold to 32 MiB (mallopt), so freed memory stays with the
/// process for the next cycle: a process-wide allocator policy, as real-time processes use (the
/// memory kept is bounded by the largest heap the process ever had). False before the first solver
/// is built: glibc's defaults stay (A/B comparison: nmpc_bench --no-heap-retention).
void setHeapRetention(bool enabled);

/// Applies the heap retention once per process if it is enabled (NmpcSolver's constructor).
void applyHeapRetention();

}  // namespace trolley_nmpc

#endif  // TROLLEY_NMPC_LINEAR_SOLVER_STATS_H
