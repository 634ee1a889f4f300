// Benchmark: wire decoding throughput and the cost of one driver control cycle (two drives,
// RPDO + SYNC + TPDOs, odometry) against the emulator over the in-process loopback.
// The last stdout line is one JSON object.
#include <chrono>
#include <cstdio>
#include <vector>

#include "trolley_base_driver/base_driver.h"
#include "trolley_base_driver/can_frame.h"
#include "trolley_base_driver/drive_emulator.h"
#include "trolley_base_driver/socket_transports.h"

#include <unistd.h>

using namespace trolley;

int main()
{
  using clock = std::chrono::steady_clock;
  // 1. gateway decode: 64 frames per datagram
  std::vector<uint8_t> datagram;
  for (int i = 0; i < 64; ++i)
  {
    can::Frame f(0x181 + (i % 4), { 0x37, 0x02, static_cast<uint8_t>(i), 0, 0, 0 });
    uint8_t buf[13];
    can::encodeGatewayFrame(f, buf);
    datagram.insert(datagram.end(), buf, buf + 13);
  }
  std::vector<can::Frame> frames;
  frames.reserve(64);
  const int reps = 20000;
  std::size_t decoded = 0;
  auto t0 = clock::now();
  for (int r = 0; r < reps; ++r)
  {
    frames.clear();
    can::decodeGatewayDatagram(datagram.data(), datagram.size(), frames);
    decoded += frames.size();
  }
  const double decode_s = std::chrono::duration<double>(clock::now() - t0).count();

  // 2. driver + emulator control cycles (driver 50 Hz, emulator 100 Hz, simulated time)
  auto bus = can::LoopbackBus::create();
  base_driver::BaseDriverParams p;
  base_driver::BaseDriver driver(p, bus->endpoint("driver"));
  base_driver::EmulatedDriveParams l, rr;
  l.node_id = p.left.node_id;
  l.polarity = p.left.polarity;
  rr.name = "right";
  rr.node_id = p.right.node_id;
  rr.polarity = p.right.polarity;
  base_driver::DriveEmulator emu(l, rr, bus->endpoint("emulator"));
  double now = 1.0;
  const int cycles = 20000;
  double driver_s = 0.0;
  for (int k = 0; k < 2 * cycles; ++k)
  {
    now += 0.01;
    emu.update(now);
    if (k % 2 == 0)
    {
      driver.setCommand(0.5, 0.2, now);
      const auto a = clock::now();
      driver.update(now);
      driver_s += std::chrono::duration<double>(clock::now() - a).count();
    }
  }
  const double cycle_us = 1e6 * driver_s / cycles;

  // 3. UDP gateway on loopback: one frame out and back (two send + two recv syscalls)
  const uint16_t port = static_cast<uint16_t>(52000 + (getpid() % 3000) * 2);
  can::UdpGatewayTransport a("127.0.0.1", port, "127.0.0.1", static_cast<uint16_t>(port + 1));
  can::UdpGatewayTransport b("127.0.0.1", static_cast<uint16_t>(port + 1), "127.0.0.1", port);
  std::string err;
  double udp_us = -1.0;
  if (a.open(err) && b.open(err))
  {
    const int n = 5000;
    int ok = 0;
    const auto u0 = clock::now();
    for (int i = 0; i < n; ++i)
    {
      can::Frame f(0x201, { 0x0F, 0, 1, 2, 3, 4 }), g;
      a.send(f, err);
      for (int spin = 0; spin < 100000 && b.receive(g, err) != can::RxStatus::kFrame; ++spin)
      {
      }
      b.send(g, err);
      for (int spin = 0; spin < 100000 && a.receive(g, err) != can::RxStatus::kFrame; ++spin)
      {
      }
      ok += g == f ? 1 : 0;
    }
    udp_us = ok == n ? 1e6 * std::chrono::duration<double>(clock::now() - u0).count() / n : -1.0;
  }
  std::printf("decoded %zu frames in %.3f s; %d driver cycles, %.2f us each; odom distance %.2f m\n", decoded, decode_s,
              cycles, cycle_us, driver.odometry().distance());
  std::printf("{\"benchmark\": \"base_driver_bench\", \"gateway_decode_mframes_per_s\": %.2f, "
              "\"driver_cycle_us\": %.2f, \"driver_cycles\": %d, \"odom_distance_m\": %.2f, "
              "\"udp_roundtrip_us\": %.1f, \"motion_allowed\": %s}\n",
              decoded / decode_s / 1e6, cycle_us, cycles, driver.odometry().distance(), udp_us,
              driver.motionAllowed() ? "true" : "false");
  return 0;
}
