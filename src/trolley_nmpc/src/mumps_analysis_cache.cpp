/// dmumps_c as seen by libipopt: counters, optional timing and the symbolic-analysis cache
/// (linear_solver_stats.h explains why and when an analysis is skipped).

#include "trolley_nmpc/linear_solver_stats.h"

#include <dlfcn.h>
#include <dmumps_c.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <mutex>
#include <vector>

namespace trolley_nmpc
{
namespace
{
using DmumpsFn = void (*)(DMUMPS_STRUC_C*);

/// Input of the last analysis performed on one MUMPS instance.
struct AnalysisKey
{
  MUMPS_INT sym{ 0 }, par{ 0 }, n{ 0 }, nz{ 0 };
  MUMPS_INT8 nnz{ 0 };
  std::vector<MUMPS_INT> irn, jcn;
  MUMPS_INT icntl[60]{};
  DMUMPS_REAL cntl[15]{};
  // MUMPS' outputs of that analysis, restored when it is reused.
  MUMPS_INT info[80]{}, infog[80]{};
  DMUMPS_REAL rinfo[40]{}, rinfog[40]{};
};

std::int64_t entries(const DMUMPS_STRUC_C* id)
{
  return id->nnz > 0 ? static_cast<std::int64_t>(id->nnz) : static_cast<std::int64_t>(id->nz);
}

bool sameInput(const AnalysisKey& k, const DMUMPS_STRUC_C* id)
{
  const std::int64_t nz = entries(id);
  return k.sym == id->sym && k.par == id->par && k.n == id->n && k.nz == id->nz && k.nnz == id->nnz &&
         id->irn != nullptr && id->jcn != nullptr && static_cast<std::int64_t>(k.irn.size()) == nz &&
         std::equal(k.irn.begin(), k.irn.end(), id->irn) && std::equal(k.jcn.begin(), k.jcn.end(), id->jcn) &&
         std::memcmp(k.icntl, id->icntl, sizeof k.icntl) == 0 && std::memcmp(k.cntl, id->cntl, sizeof k.cntl) == 0;
}

/// The analysis is a function of the structure and the controls only when no value-dependent
/// step runs in it: centralized assembled matrix, no MC64 permutation, no analysis-time scaling.
bool structureOnlyAnalysis(const DMUMPS_STRUC_C* id)
{
  const MUMPS_INT permuting = id->icntl[5], scaling = id->icntl[7], distributed = id->icntl[17], format = id->icntl[4];
  return id->par == 1 && format == 0 && distributed == 0 && permuting == 0 && (scaling == 0 || scaling == -1) &&
         id->irn != nullptr && id->jcn != nullptr && entries(id) > 0;
}

/// Reverse Cuthill-McKee order of the symmetric pattern (irn, jcn; 1-based, either triangle):
/// perm[i] = 1-based pivot position of variable i (MUMPS' PERM_IN with ICNTL(7) = 1).
std::vector<MUMPS_INT> reverseCuthillMcKee(MUMPS_INT n, const MUMPS_INT* irn, const MUMPS_INT* jcn, std::int64_t nz)
{
  std::vector<std::vector<MUMPS_INT>> adj(static_cast<std::size_t>(n));
  for (std::int64_t e = 0; e < nz; ++e)
  {
    const MUMPS_INT i = irn[e] - 1, j = jcn[e] - 1;
    if (i == j || i < 0 || j < 0 || i >= n || j >= n)
      continue;
    adj[i].push_back(j);
    adj[j].push_back(i);
  }
  for (auto& a : adj)
  {
    std::sort(a.begin(), a.end());
    a.erase(std::unique(a.begin(), a.end()), a.end());
  }
  std::vector<MUMPS_INT> order;
  order.reserve(static_cast<std::size_t>(n));
  std::vector<char> seen(static_cast<std::size_t>(n), 0);
  auto degree = [&adj](MUMPS_INT v) { return adj[v].size(); };
  // Breadth-first levels from `root`; returns the last vertex reached (a far one).
  auto bfs = [&](MUMPS_INT root, std::vector<MUMPS_INT>* out) {
    std::vector<char> mark(static_cast<std::size_t>(n), 0);
    std::vector<MUMPS_INT> queue{ root };
    mark[root] = 1;
    for (std::size_t q = 0; q < queue.size(); ++q)
    {
      std::vector<MUMPS_INT> next;
      for (MUMPS_INT w : adj[queue[q]])
        if (!mark[w] && !seen[w])
        {
          mark[w] = 1;
          next.push_back(w);
        }
      std::sort(next.begin(), next.end(), [&](MUMPS_INT a, MUMPS_INT b) { return degree(a) < degree(b); });
      queue.insert(queue.end(), next.begin(), next.end());
    }
    if (out != nullptr)
      *out = queue;
    return queue.back();
  };
  for (MUMPS_INT start = 0; start < n; ++start)
  {
    if (seen[start])
      continue;
    // Pseudo-peripheral root of this component: two sweeps from the lowest-degree unseen vertex.
    MUMPS_INT root = start;
    for (MUMPS_INT v = start; v < n; ++v)
      if (!seen[v] && degree(v) < degree(root))
        root = v;
    root = bfs(bfs(root, nullptr), nullptr);
    std::vector<MUMPS_INT> component;
    bfs(root, &component);
    for (MUMPS_INT v : component)
      seen[v] = 1;
    order.insert(order.end(), component.begin(), component.end());
  }
  std::vector<MUMPS_INT> perm(static_cast<std::size_t>(n));
  for (std::size_t pos = 0; pos < order.size(); ++pos)
    perm[order[order.size() - 1 - pos]] = static_cast<MUMPS_INT>(pos + 1);
  return perm;
}

struct Shim
{
  std::mutex mutex;
  std::map<const DMUMPS_STRUC_C*, AnalysisKey> analysed;
  std::atomic<bool> cache{ true }, timing{ false }, band{ false };
  std::vector<MUMPS_INT> perm_in;  ///< user pivot order of the analysis in progress
  std::atomic<std::int64_t> calls{ 0 }, analyses{ 0 }, reused{ 0 }, factorizations{ 0 }, solves{ 0 };
  std::atomic<std::int64_t> nanoseconds{ 0 };
  DmumpsFn real{ nullptr };
};

Shim& shim()
{
  // Never destroyed: MUMPS instances may be terminated (JOB = -2) by static destructors after ours.
  static Shim* s = new Shim;
  return *s;
}

DmumpsFn realDmumps()
{
  Shim& s = shim();
  if (s.real == nullptr)
  {
    s.real = reinterpret_cast<DmumpsFn>(dlsym(RTLD_NEXT, "dmumps_c"));
    if (s.real == nullptr)
    {
      // Without MUMPS' own entry point no solve can run: fail loudly rather than return garbage.
      std::fprintf(stderr, "trolley_nmpc: dlsym(RTLD_NEXT, \"dmumps_c\") failed: %s\n", dlerror());
      std::abort();
    }
  }
  return s.real;
}

void forward(DMUMPS_STRUC_C* id)
{
  Shim& s = shim();
  if (!s.timing.load(std::memory_order_relaxed))
  {
    realDmumps()(id);
    return;
  }
  const auto t0 = std::chrono::steady_clock::now();
  realDmumps()(id);
  s.nanoseconds += std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

LinearSolverCounters linearSolverCounters()
{
  const Shim& s = shim();
  LinearSolverCounters c;
  c.calls = s.calls.load();
  c.analyses = s.analyses.load();
  c.analyses_reused = s.reused.load();
  c.factorizations = s.factorizations.load();
  c.solves = s.solves.load();
  c.seconds = 1e-9 * static_cast<double>(s.nanoseconds.load());
  return c;
}

void setAnalysisCache(bool enabled)
{
  shim().cache = enabled;
}

bool analysisCacheEnabled()
{
  return shim().cache.load();
}

void setBandOrdering(bool enabled)
{
  shim().band = enabled;
}

void setLinearSolverTiming(bool enabled)
{
  shim().timing = enabled;
}

}  // namespace trolley_nmpc

/// Ipopt's MUMPS interface calls this instead of libdmumps' dmumps_c (see linear_solver_stats.h).
extern "C" void dmumps_c(DMUMPS_STRUC_C* id)
{
  using namespace trolley_nmpc;
  Shim& s = shim();
  ++s.calls;
  const MUMPS_INT job = id->job;
  if (job == -1 || job == -2)
  {
    {
      std::lock_guard<std::mutex> lock(s.mutex);
      s.analysed.erase(id);
    }
    forward(id);
    return;
  }
  if (job == 2)
    ++s.factorizations;
  else if (job == 3)
    ++s.solves;
  if (job != 1)
  {
    // Combined jobs (4 = 1 + 2, 6 = 1 + 2 + 3) analyse too: the analysis kept is then stale.
    if (job == 4 || job == 6)
    {
      std::lock_guard<std::mutex> lock(s.mutex);
      s.analysed.erase(id);
    }
    forward(id);
    return;
  }
  if (s.cache.load(std::memory_order_relaxed) && structureOnlyAnalysis(id))
  {
    std::lock_guard<std::mutex> lock(s.mutex);
    const auto it = s.analysed.find(id);
    if (it != s.analysed.end() && sameInput(it->second, id))
    {
      const AnalysisKey& k = it->second;
      std::memcpy(id->info, k.info, sizeof k.info);
      std::memcpy(id->infog, k.infog, sizeof k.infog);
      std::memcpy(id->rinfo, k.rinfo, sizeof k.rinfo);
      std::memcpy(id->rinfog, k.rinfog, sizeof k.rinfog);
      ++s.reused;
      return;
    }
  }
  AnalysisKey k;
  k.sym = id->sym;
  k.par = id->par;
  k.n = id->n;
  k.nz = id->nz;
  k.nnz = id->nnz;
  std::memcpy(k.icntl, id->icntl, sizeof k.icntl);
  std::memcpy(k.cntl, id->cntl, sizeof k.cntl);
  const bool cacheable = structureOnlyAnalysis(id);
  if (cacheable)
  {
    const std::int64_t nz = entries(id);
    k.irn.assign(id->irn, id->irn + nz);
    k.jcn.assign(id->jcn, id->jcn + nz);
  }
  ++s.analyses;
  const bool band = s.band.load() && id->irn != nullptr && id->jcn != nullptr && entries(id) > 0;
  MUMPS_INT* const perm_in = id->perm_in;
  if (band)
  {
    s.perm_in = reverseCuthillMcKee(id->n, id->irn, id->jcn, entries(id));
    id->perm_in = s.perm_in.data();
    id->icntl[6] = 1;
  }
  forward(id);
  if (band)
  {
    id->icntl[6] = k.icntl[6];
    id->perm_in = perm_in;
  }
  std::lock_guard<std::mutex> lock(s.mutex);
  if (cacheable && id->info[0] >= 0)
  {
    std::memcpy(k.info, id->info, sizeof k.info);
    std::memcpy(k.infog, id->infog, sizeof k.infog);
    std::memcpy(k.rinfo, id->rinfo, sizeof k.rinfo);
    std::memcpy(k.rinfog, id->rinfog, sizeof k.rinfog);
    s.analysed[id] = std::move(k);
  }
  else
    s.analysed.erase(id);
}
