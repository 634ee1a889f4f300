// A scripted CAN bus with a minimal SDO responder standing in for the drives' dictionaries:
// the rig of the driver's scripted tests (test_driver_scripted.cpp, test_driver_supervision.cpp).
#ifndef TROLLEY_BASE_DRIVER_TEST_SCRIPTED_RIG_H
#define TROLLEY_BASE_DRIVER_TEST_SCRIPTED_RIG_H

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <memory>

#include "trolley_base_driver/base_driver.h"

namespace scripted_rig
{
using namespace trolley;
using namespace trolley::base_driver;

/// A scripted bus plus a minimal SDO responder standing in for the drives' dictionaries.
struct Rig
{
  std::shared_ptr<can::ScriptedBus> bus = std::make_shared<can::ScriptedBus>();
  BaseDriverParams params;
  std::unique_ptr<BaseDriver> driver;
  double t = 0.0;
  std::vector<std::string> all;    // every frame sent, in order (master heartbeats apart)
  std::vector<double> heartbeats;  // times our own heartbeat (77F#05, master node 127) was sent
  std::map<int, uint16_t> statusword{ { 1, 0x0250 }, { 2, 0x0250 } };
  bool feedback = false;  // inject heartbeat + TPDOs each cycle

  Rig() { driver = std::make_unique<BaseDriver>(params, bus); }
  Rig(const BaseDriverParams& p, std::shared_ptr<can::ScriptedBus> b) : bus(std::move(b)), params(p)
  {
    driver = std::make_unique<BaseDriver>(params, bus);
  }

  /// One 20 ms cycle; returns the frames sent during it.
  std::vector<std::string> cycle()
  {
    if (feedback)
      for (int node : { 1, 2 })
      {
        char buf[40];
        std::snprintf(buf, sizeof(buf), "70%d#05", node);
        bus->inject(buf);
        std::snprintf(buf, sizeof(buf), "18%d#%02X%02X00000000", node, statusword[node] & 0xFF, statusword[node] >> 8);
        bus->inject(buf);
        std::snprintf(buf, sizeof(buf), "28%d#00000000", node);
        bus->inject(buf);
      }
    driver->update(t);
    std::vector<std::string> sent = bus->sent();
    bus->clearSent();
    // the master heartbeat is checked on its own (MasterHeartbeatIsPeriodic)
    const auto hb = std::remove(sent.begin(), sent.end(), std::string("77F#05"));
    if (hb != sent.end())
      heartbeats.push_back(t);
    sent.erase(hb, sent.end());
    t += 0.02;
    respondToSdo(sent);
    all.insert(all.end(), sent.begin(), sent.end());
    return sent;
  }

  void respondToSdo(const std::vector<std::string>& sent)
  {
    for (const auto& s : sent)
    {
      can::Frame f;
      ASSERT_TRUE(can::parseCandump(s, f));
      if (f.id < 0x601 || f.id > 0x67F || f.dlc != 8)
        continue;
      const uint8_t node = static_cast<uint8_t>(f.id - 0x600);
      const canopen::SdoMessage m = canopen::decodeSdo(f, false);
      if (m.kind == canopen::SdoMessage::Kind::kDownloadRequest)
        bus->injectFrame(canopen::encodeSdoDownloadResponse(node, m.index, m.subindex));
      else if (m.kind == canopen::SdoMessage::Kind::kUploadRequest)
        bus->injectFrame(canopen::encodeSdoUploadResponse(node, m.index, m.subindex, m.index == 0x1000 ? 4 : 1,
                                                          m.index == 0x1000 ? 0x00020192u : 3u));
    }
  }

  /// Runs cycles until a frame is sent (max n cycles); returns true if seen.
  bool runUntil(const std::string& frame, int n = 200)
  {
    for (int i = 0; i < n; ++i)
    {
      const auto s = cycle();
      if (std::find(s.begin(), s.end(), frame) != s.end())
        return true;
    }
    return false;
  }

  void startUp()
  {
    ASSERT_TRUE(runUntil("000#0102")) << "NMT start of node 2 never sent";
    feedback = true;
    for (int i = 0; i < 5; ++i)
      cycle();
  }

  void enable()
  {
    driver->setCommand(0.5, 0.0, t);
    auto step = [&](uint16_t sw) { statusword[1] = statusword[2] = sw; };
    ASSERT_TRUE(runUntil("201#060000000000", 3)) << "shutdown (transition 2)";
    step(0x0231);
    driver->setCommand(0.5, 0.0, t);
    ASSERT_TRUE(runUntil("201#070000000000", 3)) << "switch on (transition 3)";
    step(0x0233);
    driver->setCommand(0.5, 0.0, t);
    ASSERT_TRUE(runUntil("201#0F0000000000", 3)) << "enable operation (transition 4)";
    step(0x0237);
  }

  std::size_t indexOf(const std::string& frame) const
  {
    return static_cast<std::size_t>(std::find(all.begin(), all.end(), frame) - all.begin());
  }
};
}  // namespace scripted_rig

#endif  // TROLLEY_BASE_DRIVER_TEST_SCRIPTED_RIG_H
