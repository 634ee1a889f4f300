/// @file loc_bench.cpp
/// Benchmark of the localizer core on the simulator's core (no ROS): per map (the four scenarios
/// of config/scenarios), one robot drives a path from the scenario's start to its goal through the
/// free space (Dijkstra with clearance, pure pursuit at 0.5 m/s) with 10 people walking along and
/// across it, its trolley stack behind it in the beams, an OS1 ray-cast against the map
/// (trolley_sim/lidar.h, 2.5 cm range noise) and slipping wheel odometry. Reported, for the
/// localizer with refinement and for MCL alone:
///   pos_err_cm_rms/p99, yaw_err_deg_rms, update_ms_median/p99 with 16 and 128 rings (tracking
///   from the true start pose), global_converge_s (global localization from a uniform prior until
///   within 10 cm for 1 s), kidnap_recover_s (the robot moved 3 m along its path at t = 8 s
///   without telling the localizer, until within 10 cm again for 1 s; null: not within 30 s),
///   global_update_ms_max / kidnap_update_ms_max (the longest scan of those runs: the candidate
///   search's share per scan, filter/search_budget).
/// Update time = cloud -> 2D scan -> Localizer::process, one core. One JSON line per map, then a
/// last line with all of them. Usage: loc_bench [--quick] [scenario ...] (names of config/scenarios).

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <queue>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "trolley_localization/localizer.h"
#include "trolley_localization/localizer_params.h"
#include "trolley_sim/lidar.h"
#include "trolley_sim/people.h"
#include "trolley_sim/setup.h"

using namespace trolley::localization;
using trolley::wrapAngle;
using Clock = std::chrono::steady_clock;

namespace
{
const std::string kDir = TROLLEY_LOC_SOURCE_DIR;

/// Cells of a shortest path with clearance (8-connected Dijkstra on the distance field).
std::vector<Pose2> planPath(const DistanceField& f, double sx, double sy, double gx, double gy)
{
  const trolley::Grid& g = f.grid();
  for (double clearance : { 0.6, 0.45, 0.35, 0.25 })
  {
    int s0, s1, g0, g1;
    if (!g.worldToCell(sx, sy, s0, s1) || !g.worldToCell(gx, gy, g0, g1))
      return {};
    const int W = g.width, H = g.height;
    std::vector<double> dist(static_cast<std::size_t>(W) * H, 1e300);
    std::vector<int> prev(dist.size(), -1);
    using Q = std::pair<double, int>;
    std::priority_queue<Q, std::vector<Q>, std::greater<Q>> q;
    const int start = s1 * W + s0, goal = g1 * W + g0;
    dist[start] = 0.0;
    q.push({ 0.0, start });
    while (!q.empty())
    {
      auto [d, i] = q.top();
      q.pop();
      if (d > dist[i])
        continue;
      if (i == goal)
        break;
      const int cx = i % W, cy = i / W;
      for (int dx = -1; dx <= 1; ++dx)
        for (int dy = -1; dy <= 1; ++dy)
        {
          const int nx = cx + dx, ny = cy + dy;
          if ((dx == 0 && dy == 0) || !g.inside(nx, ny))
            continue;
          const double clear = f.cell(nx, ny);
          if (clear < clearance && std::hypot(nx - s0, ny - s1) * g.resolution > 1.0 &&
              std::hypot(nx - g0, ny - g1) * g.resolution > 1.0)
            continue;
          const double nd = d + std::hypot(dx, dy) * (1.0 + 2.0 / (0.2 + std::max(0.0, static_cast<double>(clear))));
          const int j = ny * W + nx;
          if (nd < dist[j])
          {
            dist[j] = nd;
            prev[j] = i;
            q.push({ nd, j });
          }
        }
    }
    if (prev[goal] < 0)
      continue;
    std::vector<Pose2> path;
    for (int i = goal; i >= 0; i = prev[i])
    {
      double x, y;
      g.cellToWorld(i % W, i / W, x, y);
      path.push_back({ x, y, 0.0 });
    }
    std::reverse(path.begin(), path.end());
    return path;
  }
  return {};
}

/// The map's exact rigid symmetries besides the identity: rotations by 90, 180, 270 deg about the
/// grid's centre that map every cell's occupancy onto itself (the tracking area: 3, the narrow
/// space and the hall: 1 (180 deg), the airport: none). A scan cannot tell a pose from its images.
std::vector<Pose2> mapSymmetries(const trolley::Grid& g)
{
  std::vector<Pose2> out;
  const double cx = g.origin_x + 0.5 * g.width * g.resolution, cy = g.origin_y + 0.5 * g.height * g.resolution;
  for (int k = 1; k <= 3; ++k)
  {
    if (k != 2 && g.width != g.height)
      continue;
    bool same = true;
    for (int y = 0; y < g.height && same; ++y)
      for (int x = 0; x < g.width && same; ++x)
      {
        // cell (x, y) rotated by k * 90 deg about the centre
        const int rx = k == 1 ? g.height - 1 - y : (k == 2 ? g.width - 1 - x : y);
        const int ry = k == 1 ? x : (k == 2 ? g.height - 1 - y : g.width - 1 - x);
        same = (g.at(x, y) >= 65) == (g.at(rx, ry) >= 65);
      }
    if (!same)
      continue;
    const double a = k * M_PI / 2.0, c = std::cos(a), sn = std::sin(a);
    out.push_back({ cx - (c * cx - sn * cy), cy - (sn * cx + c * cy), a });  // p -> R (p - c) + c
  }
  return out;
}

struct RunConfig
{
  int rings{ 16 };
  bool refine{ true };
  enum Mode
  {
    kTrack,
    kGlobal,
    kKidnap
  } mode{ kTrack };
  double duration{ 60.0 };
};

struct RunResult
{
  std::vector<double> pos_err, yaw_err, update_ms;
  double recover_s{ -1.0 };      ///< within 10 cm of the truth for 1 s
  double recover_sym_s{ -1.0 };  ///< within 10 cm of the truth or one of its images under the map's symmetries
};

/// Time tracking of "good for 1 s" from t_event.
struct GoodFor
{
  double since{ -1.0 };
  /// Returns true (and sets out) the first time `good` has held for 1 s.
  void step(bool good, double t, double t_event, double& out)
  {
    if (out >= 0.0)
      return;
    if (!good)
      since = -1.0;
    else if (since < 0.0)
      since = t;
    if (since >= 0.0 && t - since >= 1.0 - 1e-9)
      out = since - t_event;
  }
};

double percentile(std::vector<double> v, double q)
{
  if (v.empty())
    return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * (v.size() - 1) + 0.5))];
}

RunResult run(const trolley_sim::SimSetup& setup, const std::vector<Pose2>& path, const RunConfig& cfg)
{
  RunResult res;
  const std::vector<Pose2> symmetries = mapSymmetries(setup.grid);
  LocalizerParams lp;
  if (const char* set = std::getenv("LOC_BENCH_SET"))  // "key=value,key=value": overrides of the defaults (tuning)
  {
    std::stringstream ss(set);
    std::string kv;
    while (std::getline(ss, kv, ','))
    {
      const std::size_t eq = kv.find('=');
      const std::string key = kv.substr(0, eq), value = eq == std::string::npos ? "" : kv.substr(eq + 1);
      trolley::ParamValue v;
      if (value == "true" || value == "false")
        v = value == "true";
      else if (value.find_first_of(".eE") == std::string::npos)
        v = std::stoi(value);
      else
        v = std::stod(value);
      localizerParamTable().set(lp, key, v);
    }
  }
  lp.refine = cfg.refine;
  Localizer loc(lp);
  loc.setMap(setup.grid);
  trolley_sim::World world(setup.grid, 2.0);
  trolley_sim::LidarParams lidp;
  lidp.rings = cfg.rings;
  trolley_sim::LidarCaster lidar(lidp);
  std::mt19937_64 rng(setup.scenario.seed * 7919ULL + static_cast<uint64_t>(cfg.rings) + cfg.mode * 3);
  // people: 10, walking along the robot's path (both ways, offset sideways) and across it
  trolley_sim::PeopleParams pp;
  trolley_sim::Crowd crowd(pp);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  for (int k = 0; k < 10 && path.size() > 10; ++k)
  {
    const std::size_t a = static_cast<std::size_t>(u01(rng) * (path.size() - 1));
    const std::size_t b = std::min(path.size() - 1, a + 20 + static_cast<std::size_t>(u01(rng) * 80));
    const double side = (k % 2 ? 1.0 : -1.0) * (0.8 + u01(rng));
    std::vector<trolley_sim::Vec2> route;
    for (std::size_t i : { a, b })
    {
      const std::size_t j = std::min(path.size() - 1, i + 1);
      const double hx = path[j].x - path[i].x, hy = path[j].y - path[i].y, n = std::hypot(hx, hy) + 1e-9;
      route.push_back({ path[i].x - side * hy / n, path[i].y + side * hx / n });
    }
    crowd.add(route[k % 2], route, 0.8 + 0.4 * u01(rng));
  }
  // robot state
  Pose2 truth{ path[0].x, path[0].y,
               std::atan2(path[std::min<std::size_t>(5, path.size() - 1)].y - path[0].y,
                          path[std::min<std::size_t>(5, path.size() - 1)].x - path[0].x) };
  Pose2 odom;  // starts at the origin of the odometry frame
  if (cfg.mode == RunConfig::kGlobal)
    loc.startGlobal();
  else
    loc.setPose(truth, Eigen::Matrix3d(Eigen::Vector3d(0.01, 0.01, 0.001).asDiagonal()));
  std::normal_distribution<double> n01(0.0, 1.0);
  double slip_v = 0.0, slip_w = 0.0;
  std::size_t target = 0;
  const double dt = 0.1, t_kidnap = 8.0;
  double t_event = cfg.mode == RunConfig::kGlobal ? 0.0 : (cfg.mode == RunConfig::kKidnap ? t_kidnap : -1.0);
  GoodFor good_truth, good_sym;
  bool kidnapped = false;
  std::vector<trolley_sim::LidarPoint> pts;
  std::vector<trolley_sim::LidarObject> objects;
  Scan2D scan;
  for (double t = 0.0; t < cfg.duration; t += dt)
  {
    // drive: pure pursuit, 0.5 m/s
    while (target + 1 < path.size() && std::hypot(path[target].x - truth.x, path[target].y - truth.y) < 0.8)
      ++target;  // (at a turn-back the pursuit turns in place: v is small while the target is behind)
    if (target + 1 >= path.size())
      break;
    if (cfg.mode == RunConfig::kKidnap && !kidnapped && t >= t_kidnap)
    {  // moved 3 m along the path, the odometry does not know
      kidnapped = true;
      double s = 0.0;
      std::size_t i = target;
      while (i + 1 < path.size() && s < 3.0)
      {
        s += std::hypot(path[i + 1].x - path[i].x, path[i + 1].y - path[i].y);
        ++i;
      }
      const double dx = path[i].x - truth.x, dy = path[i].y - truth.y;
      truth.x += dx;
      truth.y += dy;
      target = i;
    }
    const double ax = path[target].x - truth.x, ay = path[target].y - truth.y;
    const double alpha = wrapAngle(std::atan2(ay, ax) - truth.yaw);
    const double v = std::fabs(alpha) > 1.0 ? 0.05 : 0.5;
    const double w = std::clamp(2.0 * v * std::sin(alpha) / 0.8 + (std::fabs(alpha) > 1.0 ? 0.8 * alpha : 0.0), -0.8,
                                0.8);
    slip_v += -slip_v * dt / 0.5 + 0.02 * std::sqrt(2.0 * dt / 0.5) * n01(rng);
    slip_w += -slip_w * dt / 0.5 + 0.03 * std::sqrt(2.0 * dt / 0.5) * n01(rng);
    for (int k = 0; k < 10; ++k)
    {
      const double h = 0.1 * dt;
      truth = compose(truth, { v * h * std::cos(0.5 * w * h), v * h * std::sin(0.5 * w * h), w * h });
      const double vo = v * (1.0 + slip_v), wo = w * (1.0 + slip_w);
      odom = compose(odom, { vo * h * std::cos(0.5 * wo * h), vo * h * std::sin(0.5 * wo * h), wo * h });
    }
    // people and the scan
    const double c = std::cos(truth.yaw), s = std::sin(truth.yaw);
    trolley_sim::OrientedBox stack{ { truth.x - 1.6 * c, truth.y - 1.6 * s }, truth.yaw, 1.25, 0.3 };
    trolley_sim::OrientedBox body{ { truth.x, truth.y }, truth.yaw, 0.35, 0.3 };
    crowd.step(dt, world, { body, stack }, { { v * c, v * s }, { v * c, v * s } });
    objects.clear();
    trolley_sim::LidarObject so;
    so.is_circle = false;
    so.box = stack;
    so.z_min = 0.0;
    so.z_max = 1.0;
    so.material = trolley_sim::Material::Stack;
    objects.push_back(so);
    for (const trolley_sim::Person& p : crowd.people())
    {
      trolley_sim::LidarObject o;
      o.centre = p.position;
      o.radius = pp.radius;
      o.z_max = pp.height;
      objects.push_back(o);
    }
    lidar.scan(world, { truth.x + 0.2 * c, truth.y + 0.2 * s, 1.3, truth.yaw }, objects, rng, pts);
    const auto t0 = Clock::now();
    CloudView view;
    view.size = pts.size();
    if (!pts.empty())
    {
      view.x = &pts[0].x;
      view.y = &pts[0].y;
      view.z = &pts[0].z;
      view.ring = &pts[0].ring;
      view.stride = view.ring_stride = sizeof(trolley_sim::LidarPoint);
    }
    ScanFilterParams sp = lp.scan;
    sp.mount = { 0.2, 0.0, 0.0 };
    sp.mount_z = 1.3;
    scanFromCloud(view, sp, scan);
    const LocalizerOutput out = loc.process(t, odom, scan);
    res.update_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
    const double ep = std::hypot(out.pose.x - truth.x, out.pose.y - truth.y);
    const double ey = std::fabs(wrapAngle(out.pose.yaw - truth.yaw));
    if (std::getenv("LOC_BENCH_TRACE"))
      std::fprintf(stderr,
                   "refine %d mode %d rings %d t %.1f out %s state %s has %d err %.3f %.2f n %d inj %d ess %.0f w %.3f "
                   "%.3f %.3f ref %d inl %.2f ms %.1f\n",
                   cfg.refine, cfg.mode, cfg.rings, t, toString(out.outcome), toString(out.state), out.has_pose, ep,
                   ey * 57.3, out.particles, out.filter.injected, out.filter.ess, out.filter.w_avg, out.filter.w_slow,
                   out.filter.w_fast, out.refined, out.match.inlier_ratio, res.update_ms.back()),
          std::fprintf(stderr, "    lik truth %.4f est %.4f nearest %.3f\n",
                       loc.filter().beamLikelihood(truth, scan.points),
                       loc.filter().beamLikelihood(out.pose, scan.points), [&] {
                         double m = 1e9;
                         for (const Particle& q : loc.filter().particles())
                           m = std::min(m, std::hypot(q.pose.x - truth.x, q.pose.y - truth.y) +
                                               std::fabs(wrapAngle(q.pose.yaw - truth.yaw)));
                         return m;
                       }());
    const bool good = out.has_pose && out.state == LocalizerState::kTracking && ep < 0.1;
    bool good_image = good;
    for (const Pose2& sym : symmetries)
    {
      const Pose2 image = compose(sym, truth);
      good_image = good_image || (out.has_pose && out.state == LocalizerState::kTracking &&
                                  std::hypot(out.pose.x - image.x, out.pose.y - image.y) < 0.1);
    }
    if (cfg.mode == RunConfig::kTrack && t >= 1.0)
    {
      res.pos_err.push_back(out.has_pose ? ep : 1e3);
      res.yaw_err.push_back(out.has_pose ? ey : M_PI);
    }
    if (t_event >= 0.0 && t >= t_event && (cfg.mode != RunConfig::kKidnap || kidnapped))
    {
      good_truth.step(good, t, t_event, res.recover_s);
      good_sym.step(good_image, t, t_event, res.recover_sym_s);
      if (t - t_event > 30.0 || res.recover_s >= 0.0)
        break;
    }
  }
  return res;
}

std::string num(double v, int prec = 3)
{
  if (v < 0.0 || !std::isfinite(v))
    return "null";
  std::ostringstream o;
  o.precision(prec);
  o << std::fixed << v;
  return o.str();
}

std::string variant(const trolley_sim::SimSetup& setup, const std::vector<Pose2>& path, bool refine, double dur)
{
  std::ostringstream o;
  o << "{";
  for (int rings : { 16, 128 })
  {
    if (std::getenv("LOC_BENCH_ONLY"))
      break;
    RunConfig cfg;
    cfg.rings = rings;
    cfg.refine = refine;
    cfg.duration = dur;
    const RunResult r = run(setup, path, cfg);
    double se = 0.0, sy = 0.0;
    for (double e : r.pos_err)
      se += e * e;
    for (double e : r.yaw_err)
      sy += e * e;
    const double n = std::max<std::size_t>(1, r.pos_err.size());
    const std::string sfx = rings == 16 ? "" : "_128";
    o << "\"pos_err_cm_rms" << sfx << "\": " << num(100.0 * std::sqrt(se / n), 2) << ", \"pos_err_cm_p99" << sfx
      << "\": " << num(100.0 * percentile(r.pos_err, 0.99), 2) << ", \"yaw_err_deg_rms" << sfx
      << "\": " << num(std::sqrt(sy / n) * 180.0 / M_PI, 3) << ", \"update_ms_median" << sfx
      << "\": " << num(percentile(r.update_ms, 0.5), 3) << ", \"update_ms_p99" << sfx
      << "\": " << num(percentile(r.update_ms, 0.99), 3) << ", ";
  }
  RunConfig g;
  g.refine = refine;
  if (std::getenv("LOC_BENCH_ONLY"))
  {
    g.mode = std::string(std::getenv("LOC_BENCH_ONLY")) == "global" ? RunConfig::kGlobal : RunConfig::kKidnap;
    g.duration = 40.0;
    const RunResult r = run(setup, path, g);
    return "{\"only\": " + num(r.recover_s, 1) + ", \"only_sym\": " + num(r.recover_sym_s, 1) + "}";
  }
  g.mode = RunConfig::kGlobal;
  g.duration = 40.0;
  RunConfig k = g;
  k.mode = RunConfig::kKidnap;
  const RunResult rg = run(setup, path, g), rk = run(setup, path, k);
  o << "\"global_converge_s\": " << num(rg.recover_s, 1) << ", \"global_converge_sym_s\": " << num(rg.recover_sym_s, 1)
    << ", \"kidnap_recover_s\": " << num(rk.recover_s, 1) << ", \"kidnap_recover_sym_s\": " << num(rk.recover_sym_s, 1)
    << ", \"global_update_ms_max\": " << num(percentile(rg.update_ms, 1.0), 1)
    << ", \"kidnap_update_ms_max\": " << num(percentile(rk.update_ms, 1.0), 1) << "}";
  return o.str();
}
}  // namespace

int main(int argc, char** argv)
{
  std::vector<std::string> names;
  double dur = 60.0;
  for (int i = 1; i < argc; ++i)
  {
    const std::string a = argv[i];
    if (a == "--quick")
      dur = 20.0;
    else
      names.push_back(a);
  }
  if (names.empty())
    names = { "tracking", "narrow_space", "populated_hall", "airport" };
  std::string all = "{\"benchmark\": \"loc_bench\", \"maps\": {";
  for (std::size_t m = 0; m < names.size(); ++m)
  {
    trolley_sim::SimSetup setup;
    try
    {
      setup = trolley_sim::loadSetup(kDir + "/../../config/scenarios/" + names[m] + ".yaml", kDir + "/../../maps");
    }
    catch (const std::exception& e)
    {
      std::fprintf(stderr, "loc_bench: %s\n", e.what());
      return 1;
    }
    DistanceFieldParams fp;
    fp.max_distance = 3.0;
    const DistanceField field(setup.grid, fp);
    const auto& sc = setup.scenario;
    std::vector<Pose2> path = planPath(field, sc.start.x, sc.start.y, sc.goal.x, sc.goal.y);
    if (path.size() < 20)
    {
      std::fprintf(stderr, "loc_bench: no path from start to goal in %s\n", names[m].c_str());
      return 1;
    }
    // there and back again until it is long enough for every run (short maps: the tracking area)
    const std::vector<Pose2> leg = path;
    double length = 0.0;
    for (std::size_t i = 1; i < leg.size(); ++i)
      length += std::hypot(leg[i].x - leg[i - 1].x, leg[i].y - leg[i - 1].y);
    for (int k = 1; length * k < 0.6 * (dur + 10.0); ++k)
    {
      if (k % 2)
        path.insert(path.end(), leg.rbegin() + 1, leg.rend());
      else
        path.insert(path.end(), leg.begin() + 1, leg.end());
    }
    const std::string line = "{\"map\": \"" + sc.map +
                             "\", \"map_symmetries\": " + std::to_string(mapSymmetries(setup.grid).size()) +
                             ", \"refined\": " + variant(setup, path, true, dur) +
                             ", \"mcl_only\": " + variant(setup, path, false, dur) + "}";
    std::printf("%s\n", line.c_str());
    std::fflush(stdout);
    all += (m ? ", " : "") + std::string("\"") + names[m] + "\": " + line;
  }
  std::printf("%s}}\n", all.c_str());
  return 0;
}
