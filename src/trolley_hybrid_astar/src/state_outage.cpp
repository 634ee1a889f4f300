#include "trolley_hybrid_astar/state_outage.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace trolley_hybrid_astar
{

StateOutage::StateOutage(double patience) : patience_(patience)
{
  if (!std::isfinite(patience) || patience < 0.0)
    throw std::invalid_argument("parameter 'link_patience': must be finite and >= 0 (0: wait for ever), got " +
                                std::to_string(patience));
}

bool StateOutage::update(double now, bool usable, const std::string& status)
{
  if (usable)
  {
    reset();
    return false;
  }
  if (!out())
    since_ = now;
  if (!status.empty())
    status_ = status;
  return patience_ > 0.0 && now - since_ > patience_;
}

void StateOutage::reset()
{
  since_ = -1.0;
  status_.clear();
}

std::string StateOutage::message(double now) const
{
  char d[32];
  std::snprintf(d, sizeof d, "%.1f", duration(now));
  const std::string why = status_.empty() ? std::string("no /trolley/state") : status_;
  const bool follower = status_.find("follower") != std::string::npos;
  return (follower ? "link to the follower lost for " : "/trolley/state stale or invalid for ") + std::string(d) +
         " s (" + why + "); robots stopped";
}

}  // namespace trolley_hybrid_astar
