#include "trolley_base_driver/fault_injection.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <sstream>
#include <vector>

namespace trolley
{
namespace base_driver
{

namespace
{
using Kind = FaultRequest::Kind;

/// One kind of request: its keys, which of them are required (table, as the grammar).
struct KindSpec
{
  const char* name;
  Kind kind;
  std::vector<const char*> required;
  std::vector<const char*> optional;
};

const std::vector<KindSpec>& specs()
{
  static const std::vector<KindSpec> kSpecs = {
    { "can_loss", Kind::kCanLoss, { "fraction", "duration" }, {} },
    { "latency", Kind::kLatency, { "delay", "duration" }, {} },
    { "emcy", Kind::kEmcy, { "code" }, { "drive", "duration" } },
    { "heartbeat_loss", Kind::kHeartbeatLoss, { "duration" }, { "drive" } },
    { "dropout", Kind::kDropout, { "duration" }, { "drive" } },
    { "powerloss", Kind::kPowerLoss, { "duration" }, { "drive" } },
  };
  return kSpecs;
}

constexpr double kMaxDuration = 3600.0;  ///< [s]
constexpr double kMaxDelay = 5.0;        ///< [s]

bool parseDouble(const std::string& text, double& out)
{
  if (text.empty())
    return false;
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (errno != 0 || end != text.c_str() + text.size() || !std::isfinite(v))
    return false;
  out = v;
  return true;
}

bool parseCode(const std::string& text, uint16_t& out)
{
  if (text.empty() || text[0] == '-' || text[0] == '+')
    return false;
  errno = 0;
  char* end = nullptr;
  const unsigned long v = std::strtoul(text.c_str(), &end, 0);
  if (errno != 0 || end != text.c_str() + text.size() || v == 0 || v > 0xFFFF)
    return false;
  out = static_cast<uint16_t>(v);
  return true;
}

bool parseDrive(const std::string& text, int& out)
{
  if (text == "left")
    out = 0;
  else if (text == "right")
    out = 1;
  else if (text == "both")
    out = -1;
  else
    return false;
  return true;
}

void fail(std::string& error, const std::string& text, const std::string& why)
{
  error = "fault request '" + text + "': " + why + "; expected one of: " + faultGrammar();
}

/// "fault left 0x2310" / "dropout right 1.0" / "powerloss left 0.5" -> key=value form.
bool legacyToPairs(std::vector<std::string>& words)
{
  if (words.size() != 3 || words[1].find('=') != std::string::npos)
    return false;
  if (words[0] == "fault")
    words = { "emcy", "drive=" + words[1], "code=" + words[2] };
  else if (words[0] == "dropout" || words[0] == "powerloss")
    words = { words[0], "drive=" + words[1], "duration=" + words[2] };
  else
    return false;
  return true;
}
}  // namespace

const char* toString(FaultRequest::Kind k)
{
  for (const auto& s : specs())
    if (s.kind == k)
      return s.name;
  return "?";
}

const char* faultGrammar()
{
  return "'can_loss fraction=F duration=S' | 'latency delay=D duration=S' | "
         "'emcy code=C [drive=left|right|both] [duration=S]' | 'heartbeat_loss duration=S [drive=W]' | "
         "'dropout duration=S [drive=W]' | 'powerloss duration=S [drive=W]' "
         "(F in (0, 1], 0 < D <= 5 s, 0 < S <= 3600 s, C = 0x0001..0xFFFF)";
}

bool parseFaultRequest(const std::string& text, FaultRequest& out, std::string& error)
{
  std::vector<std::string> words;
  {
    std::istringstream in(text);
    std::string w;
    while (in >> w)
      words.push_back(w);
  }
  if (words.empty())
  {
    fail(error, text, "empty request");
    return false;
  }
  legacyToPairs(words);
  const KindSpec* spec = nullptr;
  for (const auto& s : specs())
    if (words[0] == s.name)
      spec = &s;
  if (spec == nullptr)
  {
    fail(error, text, "unknown fault kind '" + words[0] + "'");
    return false;
  }
  std::map<std::string, std::string> pairs;
  for (std::size_t i = 1; i < words.size(); ++i)
  {
    const std::size_t eq = words[i].find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == words[i].size())
    {
      fail(error, text, "'" + words[i] + "' is not key=value");
      return false;
    }
    const std::string key = words[i].substr(0, eq);
    bool known = false;
    for (const auto* lists : { &spec->required, &spec->optional })
      for (const char* k : *lists)
        known = known || key == k;
    if (!known)
    {
      fail(error, text, "'" + key + "' is not a key of " + spec->name);
      return false;
    }
    if (!pairs.emplace(key, words[i].substr(eq + 1)).second)
    {
      fail(error, text, "key '" + key + "' given twice");
      return false;
    }
  }
  for (const char* k : spec->required)
    if (pairs.find(k) == pairs.end())
    {
      fail(error, text, std::string("missing '") + k + "='");
      return false;
    }

  FaultRequest r;
  r.kind = spec->kind;
  for (const auto& kv : pairs)
  {
    const std::string& key = kv.first;
    const std::string& value = kv.second;
    const std::string bad = "bad value '" + value + "' for " + key;
    if (key == "fraction")
    {
      if (!parseDouble(value, r.fraction) || r.fraction <= 0.0 || r.fraction > 1.0)
      {
        fail(error, text, bad + ": must be a number in (0, 1]");
        return false;
      }
    }
    else if (key == "delay")
    {
      if (!parseDouble(value, r.delay) || r.delay <= 0.0 || r.delay > kMaxDelay)
      {
        fail(error, text, bad + ": must be a number of seconds in (0, 5]");
        return false;
      }
    }
    else if (key == "duration")
    {
      if (!parseDouble(value, r.duration) || r.duration <= 0.0 || r.duration > kMaxDuration)
      {
        fail(error, text, bad + ": must be a number of seconds in (0, 3600]");
        return false;
      }
    }
    else if (key == "code")
    {
      if (!parseCode(value, r.code))
      {
        fail(error, text, bad + ": must be an EMCY code 0x0001..0xFFFF");
        return false;
      }
    }
    else if (key == "drive")
    {
      if (!parseDrive(value, r.drive))
      {
        fail(error, text, bad + ": must be left, right or both");
        return false;
      }
    }
  }
  out = r;
  return true;
}

std::string describe(const FaultRequest& r)
{
  std::ostringstream o;
  o << toString(r.kind);
  const char* drive = r.drive == 0 ? "left" : r.drive == 1 ? "right" : "both";
  switch (r.kind)
  {
    case Kind::kCanLoss:
      o << " fraction=" << r.fraction << " duration=" << r.duration;
      break;
    case Kind::kLatency:
      o << " delay=" << r.delay << " duration=" << r.duration;
      break;
    case Kind::kEmcy:
    {
      char buf[16];
      std::snprintf(buf, sizeof(buf), "0x%04X", r.code);
      o << " code=" << buf << " drive=" << drive;
      if (r.duration > 0.0)
        o << " duration=" << r.duration;
      break;
    }
    case Kind::kHeartbeatLoss:
    case Kind::kDropout:
    case Kind::kPowerLoss:
      o << " duration=" << r.duration << " drive=" << drive;
      break;
  }
  return o.str();
}

}  // namespace base_driver
}  // namespace trolley
