/// @file selector_text.h
/// printf-style formatting of the behavior selector's reasons, shared by behavior_selector.cpp and
/// selector_support.cpp (internal to trolley_fsa_core). No ROS.
#ifndef TROLLEY_FSA_SELECTOR_TEXT_H
#define TROLLEY_FSA_SELECTOR_TEXT_H

#include <cstdio>
#include <string>

namespace trolley_fsa
{
namespace detail
{
/// `fmt` with up to three numbers, e.g. format("person at %.1f m", rho).
inline std::string format(const char* fmt, double a, double b = 0.0, double c = 0.0)
{
  char buf[160];
  std::snprintf(buf, sizeof(buf), fmt, a, b, c);
  return buf;
}
}  // namespace detail
}  // namespace trolley_fsa

#endif  // TROLLEY_FSA_SELECTOR_TEXT_H
