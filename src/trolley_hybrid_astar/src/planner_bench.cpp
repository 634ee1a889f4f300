// planner_bench: Hybrid A* against OMPL's RRT* (and BIT*) on the workspace maps.
//
// For every case of config/bench_cases.yaml (map, trolley count, start, goal): our planner is run
// `--runs` times from a cold heuristic cache (median / p99 of the planning time), its path
// checked by the independent validator; then the same problem (same bounds, same
// StateValidityChecker, Reeds-Shepp space of the same turning radius) goes through
// ompl::tools::Benchmark with RRT* and BIT*, each with the cost threshold set to our path
// length and at most --rrt-time seconds per run: the time to reach a path no longer than ours is
// reported (null when never reached). The last stdout line is one JSON object, one key per case.
// plan_ms_* are wall times; plan_cpu_ms_median is the planning thread's CPU time (shows how much
// of the wall time is other processes' load on this shared machine). The reverse cases of
// config/bench_cases_reverse.yaml (dead end, turn-around; the unit tests' synthetic maps, per-case
// params, no RRT*) are read as well unless --cases is given (repeatable); code and cusps are
// reported for every case, and a NO_PATH is timed over all runs.
//
// Usage: planner_bench [--cases FILE] [--maps DIR] [--runs N] [--rrt-runs N] [--rrt-time S]
//                      [--no-rrt] [--only NAME] [--param name=value ...]

#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/spaces/ReedsSheppStateSpace.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/tools/benchmark/Benchmark.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include "trolley_hybrid_astar/param_table.h"
#include "trolley_hybrid_astar/path_validator.h"
#include "trolley_hybrid_astar/planner_core.h"
#include "trolley_map_server/map_loader.h"

#include "../test/unit/test_maps.h"  // the unit tests' synthetic maps ("synthetic:<name>" cases)

namespace ob = ompl::base;
namespace og = ompl::geometric;
using namespace trolley_hybrid_astar;

namespace
{
struct Case
{
  std::string name, map;
  int trolleys{ 0 };
  Pose2 start, goal;
  bool rrt{ true };                                         ///< compare with RRT* / BIT*
  std::vector<std::pair<std::string, std::string>> params;  ///< overrides, as --param
};

struct Options
{
  std::vector<std::string> cases{ TROLLEY_BENCH_CASES, TROLLEY_BENCH_REVERSE_CASES };
  bool default_cases{ true };
  std::string maps{ TROLLEY_MAPS_DIR };
  int runs{ 20 };
  int rrt_runs{ 3 };
  double rrt_time{ 10.0 };
  bool rrt{ true };
  std::string only;
  std::vector<std::pair<std::string, std::string>> overrides;  ///< --param name=value
};

/// --param name=value through the nodelet's parameter table (the same keys, types and units as
/// config/planner.yaml): "true"/"false" are bools, integers ints, other numbers doubles.
void applyOverride(PlannerParams& p, const std::string& name, const std::string& text)
{
  PlannerConfig config;
  config.planner = p;
  ParamValue v = ParamValue::ofString(text);
  char* end = nullptr;
  if (text == "true" || text == "false")
    v = ParamValue::ofBool(text == "true");
  else if (const long i = std::strtol(text.c_str(), &end, 10); !text.empty() && *end == '\0')
    v = ParamValue::ofInt(static_cast<int>(i));
  else if (const double d = std::strtod(text.c_str(), &end); !text.empty() && *end == '\0')
    v = ParamValue::ofDouble(d);
  setPlannerParam(config, name, v);
  p = config.planner;
}

double percentile(std::vector<double> v, double q)
{
  if (v.empty())
    return NAN;
  std::sort(v.begin(), v.end());
  const double pos = q * (v.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(std::floor(pos)), hi = std::min(v.size() - 1, lo + 1);
  return v[lo] + (pos - lo) * (v[hi] - v[lo]);
}

std::string num(double v, int prec = 3)
{
  if (!std::isfinite(v))
    return "null";
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(prec);
  s << v;
  return s.str();
}

/// Median time [ms] over the runs in which `planner` reached an exact path no longer than
/// `length` (`reached` counts them); NaN when no run did.
double timeToLength(const ompl::tools::Benchmark::CompleteExperiment& exp, const std::string& planner, double length,
                    int& reached)
{
  std::vector<double> times;
  reached = 0;
  for (const auto& p : exp.planners)
  {
    if (p.name.find(planner) == std::string::npos)
      continue;
    for (const auto& run : p.runs)
    {
      auto get = [&](const char* key) {
        auto it = run.find(key);
        return it == run.end() ? std::string() : it->second;
      };
      if (get("solved BOOLEAN") != "1" || get("approximate solution BOOLEAN") == "1")
        continue;
      const std::string len = get("solution length REAL");
      if (len.empty() || std::stod(len) > length + 1e-6)
        continue;
      times.push_back(1000.0 * std::stod(get("time REAL")));
      ++reached;
    }
  }
  return times.empty() ? NAN : percentile(times, 0.5);
}
}  // namespace

int main(int argc, char** argv)
{
  Options opt;
  for (int i = 1; i < argc; ++i)
  {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc)
      {
        std::cerr << "missing value after " << a << "\n";
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--cases")
    {
      if (opt.default_cases)
        opt.cases.clear();
      opt.default_cases = false;
      opt.cases.push_back(next());
    }
    else if (a == "--maps")
      opt.maps = next();
    else if (a == "--runs")
      opt.runs = std::max(1, std::stoi(next()));
    else if (a == "--rrt-runs")
      opt.rrt_runs = std::max(1, std::stoi(next()));
    else if (a == "--rrt-time")
      opt.rrt_time = std::stod(next());
    else if (a == "--no-rrt")
      opt.rrt = false;
    else if (a == "--only")
      opt.only = next();
    else if (a == "--param")
    {
      const std::string kv = next();
      const auto eq = kv.find('=');
      if (eq == std::string::npos)
      {
        std::cerr << "--param expects name=value\n";
        return 2;
      }
      opt.overrides.emplace_back(kv.substr(0, eq), kv.substr(eq + 1));
    }
    else
    {
      std::cerr << "unknown argument " << a << "\n";
      return 2;
    }
  }
  ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
  ompl::RNG::setSeed(42);

  std::vector<Case> cases;
  for (const std::string& file : opt.cases)
    try
    {
      const YAML::Node root = YAML::LoadFile(file);
      for (const auto& c : root["cases"])
      {
        const auto s = c["start"].as<std::vector<double>>(), g = c["goal"].as<std::vector<double>>();
        Case k;
        k.name = c["name"].as<std::string>();
        k.map = c["map"].as<std::string>();
        k.trolleys = c["trolleys"].as<int>();
        k.start = { s.at(0), s.at(1), s.at(2) };
        k.goal = { g.at(0), g.at(1), g.at(2) };
        k.rrt = !c["rrt"] || c["rrt"].as<bool>();
        for (const auto& kv : c["params"])
          k.params.emplace_back(kv.first.as<std::string>(), kv.second.as<std::string>());
        cases.push_back(k);
      }
    }
    catch (const std::exception& e)
    {
      std::cerr << "planner_bench: cannot read cases " << file << ": " << e.what() << "\n";
      return 1;
    }

  std::ostringstream json;
  json << "{";
  bool first = true;
  for (const auto& c : cases)
  {
    if (!opt.only.empty() && c.name != opt.only)
      continue;
    trolley::Grid grid;
    try
    {
      if (c.map == "synthetic:dead_end")
        grid = test_maps::deadEnd();
      else if (c.map == "synthetic:turn_around")
        grid = test_maps::turnAround();
      else
        grid = trolley::loadMap(opt.maps + "/" + c.map + ".yaml");
    }
    catch (const std::exception& e)
    {
      std::cerr << "planner_bench: " << e.what() << "\n";
      return 1;
    }
    trolley::AssemblyParams assembly;
    assembly.trolley_count = c.trolleys;
    PlannerParams params;
    params.time_budget = 10.0;
    try
    {
      for (const auto& o : c.params)
        applyOverride(params, o.first, o.second);
      for (const auto& o : opt.overrides)
        applyOverride(params, o.first, o.second);
      params.validate();
    }
    catch (const std::exception& e)
    {
      std::cerr << e.what() << "\n";
      return 2;
    }
    PlannerCore core(assembly, params);
    core.setMap(grid);

    std::vector<double> times, cpu_times;
    PlanResult result;
    for (int r = 0; r < opt.runs; ++r)
    {
      core.planner()->clearHeuristicCache();
      timespec c0, c1;
      clock_gettime(CLOCK_THREAD_CPUTIME_ID, &c0);
      result = core.plan(c.start, c.goal);
      clock_gettime(CLOCK_THREAD_CPUTIME_ID, &c1);
      cpu_times.push_back(1e3 * (c1.tv_sec - c0.tv_sec) + 1e-6 * (c1.tv_nsec - c0.tv_nsec));
      times.push_back(result.plan_ms);
      if (result.code == PlanCode::TIMEOUT)
        break;  // (a NO_PATH is timed over all runs: how fast the planner says so)
    }
    const bool success = result.code == PlanCode::SUCCEEDED;
    ValidationOptions vo;
    vo.max_steer = params.max_steer;
    vo.allow_reverse = params.allow_reverse;
    vo.min_clearance = 0.5 * assembly.safety_margin;
    const ValidationReport v = success ? validatePath(grid, assembly, result.path, vo) : ValidationReport();
    const SearchStats& st = core.planner()->lastStats();
    std::printf("%s: %s, %.1f m, %d expansions, median %.1f ms (last: search %.1f, post %.1f, smoothed %d), "
                "valid %d (%s), clearance %.3f m, max steer %.1f deg\n",
                c.name.c_str(), toString(result.code), result.length_m, result.expansions, percentile(times, 0.5),
                st.search_ms, st.postprocess_ms, st.smoothed ? 1 : 0, v.valid ? 1 : 0, v.reason.c_str(),
                v.min_clearance_m, v.max_steer_rad * 180.0 / M_PI);
    std::fflush(stdout);

    double rrt_ms = NAN, bit_ms = NAN;
    int rrt_reached = 0, bit_reached = 0;
    if (opt.rrt && c.rrt && success)
    {
      // Reeds-Shepp (reversing allowed, so RRT* may find shorter paths than our forward-only
      // ones): OMPL 1.5's Dubins space aborts on rare inputs that RRT*'s millions of distance
      // calls do reach, and RRT* wants a symmetric distance.
      auto dubins = std::make_shared<ob::ReedsSheppStateSpace>(core.planner()->turningRadius());
      dubins->setBounds(core.spaceInformation()->getStateSpace()->as<ob::SE2StateSpace>()->getBounds());
      og::SimpleSetup ss(dubins);
      ss.setStateValidityChecker(std::make_shared<AssemblyValidityChecker>(ss.getSpaceInformation(), core.checker()));
      ss.getSpaceInformation()->setStateValidityCheckingResolution(params.collision_step /
                                                                   (dubins->getMaximumExtent()));
      ob::ScopedState<> s(dubins), g(dubins);
      AssemblyStateSpace::fromPose(c.start, s.get());
      AssemblyStateSpace::fromPose(c.goal, g.get());
      ss.setStartAndGoalStates(s, g, 0.05);
      auto obj = std::make_shared<ob::PathLengthOptimizationObjective>(ss.getSpaceInformation());
      obj->setCostThreshold(ob::Cost(result.length_m));
      ss.setOptimizationObjective(obj);
      ss.setup();
      for (const char* name : { "RRTstar", "BITstar" })
      {
        ompl::tools::Benchmark bench(ss, c.name);
        if (std::string(name) == "RRTstar")
          bench.addPlanner(std::make_shared<og::RRTstar>(ss.getSpaceInformation()));
        else
          bench.addPlanner(std::make_shared<og::BITstar>(ss.getSpaceInformation()));
        ompl::tools::Benchmark::Request req(opt.rrt_time, 4096.0, std::string(name) == "RRTstar" ? opt.rrt_runs : 1,
                                            0.5, false, false, false);
        bench.benchmark(req);
        if (std::string(name) == "RRTstar")
          rrt_ms = timeToLength(bench.getRecordedExperimentData(), name, result.length_m, rrt_reached);
        else
          bit_ms = timeToLength(bench.getRecordedExperimentData(), name, result.length_m, bit_reached);
      }
      std::printf("  RRT*: %s ms to equal length (%d/%d runs), BIT*: %s ms (%d/1)\n", num(rrt_ms, 1).c_str(),
                  rrt_reached, opt.rrt_runs, num(bit_ms, 1).c_str(), bit_reached);
      std::fflush(stdout);
    }

    json << (first ? "" : ", ") << "\"" << c.name << "\": {"
         << "\"plan_ms_median\": " << num(percentile(times, 0.5))
         << ", \"plan_ms_p99\": " << num(percentile(times, 0.99))
         << ", \"plan_cpu_ms_median\": " << num(percentile(cpu_times, 0.5)) << ", \"expansions\": " << result.expansions
         << ", \"path_length_m\": " << num(success ? result.length_m : NAN)
         << ", \"min_clearance_m\": " << num(success ? v.min_clearance_m : NAN)
         << ", \"max_steer_deg\": " << num(success ? v.max_steer_rad * 180.0 / M_PI : NAN, 2)
         << ", \"success\": " << (success ? "true" : "false") << ", \"code\": \"" << toString(result.code) << "\""
         << ", \"cusps\": " << (success ? cuspIndices(result.path).size() : 0)
         << ", \"valid\": " << (v.valid ? "true" : "false") << ", \"rrtstar_ms_to_equal_length\": " << num(rrt_ms, 1)
         << ", \"rrtstar_runs\": " << (opt.rrt && c.rrt && success ? opt.rrt_runs : 0)
         << ", \"rrtstar_runs_reached\": " << rrt_reached << ", \"bitstar_ms_to_equal_length\": " << num(bit_ms, 1)
         << ", \"speedup_vs_rrtstar\": " << num(rrt_ms / percentile(times, 0.5), 1) << "}";
    first = false;
  }
  json << "}";
  std::cout << json.str() << std::endl;
  return 0;
}
