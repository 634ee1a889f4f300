#include "trolley_hybrid_astar/footprint.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace trolley_hybrid_astar
{

namespace
{
trolley::Box expand(trolley::Box b, double dx, double margin)
{
  b.x_min += dx - margin;
  b.x_max += dx + margin;
  b.y_min -= margin;
  b.y_max += margin;
  return b;
}
}  // namespace

AssemblyFootprint::AssemblyFootprint(const trolley::AssemblyParams& assembly, double margin)
{
  assembly.validate();
  if (!std::isfinite(margin) || margin < 0.0)
    throw std::invalid_argument("footprint margin must be >= 0, got " + std::to_string(margin));
  margin_ = margin;
  l_ = assembly.stackLength();
  parts_.push_back({ "stack", expand(assembly.stackBox(), 0.0, margin) });
  parts_.push_back({ "leader", expand(assembly.robotBox(), 0.5 * l_, margin) });
  parts_.push_back({ "follower", expand(assembly.robotBox(), -0.5 * l_, margin) });

  circumscribed_ = 0.0;
  for (const auto& p : parts_)
    for (const auto& c : corners(p.box, 0.0, 0.0, 0.0))
      circumscribed_ = std::max(circumscribed_, std::hypot(c.x, c.y));
  // The stack box is centred on the origin; the robots only add area.
  const trolley::Box& s = parts_.front().box;
  inscribed_ = std::min({ s.x_max, -s.x_min, s.y_max, -s.y_min });
}

std::array<Point2, 4> AssemblyFootprint::corners(const trolley::Box& b, double x, double y, double theta)
{
  const double c = std::cos(theta), s = std::sin(theta);
  auto tf = [&](double bx, double by) { return Point2{ x + c * bx - s * by, y + s * bx + c * by }; };
  return { tf(b.x_min, b.y_min), tf(b.x_max, b.y_min), tf(b.x_max, b.y_max), tf(b.x_min, b.y_max) };
}

}  // namespace trolley_hybrid_astar
