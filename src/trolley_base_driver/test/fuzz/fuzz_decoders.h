#ifndef TROLLEY_BASE_DRIVER_FUZZ_DECODERS_H
#define TROLLEY_BASE_DRIVER_FUZZ_DECODERS_H

/// @file fuzz_decoders.h
/// One fuzz iteration over the decoders that face the wire: gateway datagrams, candump text,
/// SDO/EMCY/statusword decoding, and the drive emulator and driver fed with whatever decoded.
/// Shared by the libFuzzer target and the always-on gtest replay. Aborts on a broken invariant.

#include <cstdint>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "trolley_base_driver/base_driver.h"
#include "trolley_base_driver/can_frame.h"
#include "trolley_base_driver/canopen.h"
#include "trolley_base_driver/cia402.h"
#include "trolley_base_driver/drive_emulator.h"
#include "trolley_base_driver/fault_injection.h"

namespace trolley
{
namespace fuzz
{

inline void check(bool ok)
{
  if (!ok)
    std::abort();
}

inline void fuzzDecoders(const uint8_t* data, std::size_t size)
{
  using namespace trolley::can;
  std::vector<Frame> frames;
  std::string err;
  const bool ok = decodeGatewayDatagram(data, size, frames, &err);
  check(ok || !err.empty());
  for (const Frame& f : frames)
  {
    check(f.valid());
    uint8_t buf[kGatewayFrameSize];
    encodeGatewayFrame(f, buf);
    Frame g;
    check(decodeGatewayFrame(buf, sizeof(buf), g));
    check(f == g);
    Frame h;
    check(parseCandump(toCandump(f), h));
    check(f == h);
  }
  // the same bytes as candump text
  Frame t;
  const std::string text(reinterpret_cast<const char*>(data), size);
  if (parseCandump(text, t, &err))
  {
    check(t.valid());
    Frame u;
    check(parseCandump(toCandump(t), u));
    check(t == u);
    frames.push_back(t);
  }
  // the emulator's fault request grammar: whatever parses describes itself canonically
  {
    base_driver::FaultRequest r, again;
    std::string why;
    if (base_driver::parseFaultRequest(text, r, why))
    {
      check(base_driver::parseFaultRequest(base_driver::describe(r), again, why));
      check(base_driver::describe(again) == base_driver::describe(r));
    }
    else
    {
      check(!why.empty());
    }
  }
  // protocol decoders and both state machines on whatever decoded
  base_driver::EmulatedDrive drive(base_driver::EmulatedDriveParams{});
  std::vector<Frame> tx;
  drive.powerOn(0.0, tx);
  base_driver::BaseDriverParams params;
  base_driver::DriveChannel channel(params.left, params);
  channel.beginConfiguration(0.0, tx);
  double now = 0.0;
  for (const Frame& f : frames)
  {
    now += 0.01;
    canopen::decodeSdo(f, true);
    canopen::decodeSdo(f, false);
    uint8_t node = 0;
    canopen::Emcy e;
    if (canopen::decodeEmcy(f, node, e))
      check(!e.describe().empty());
    if (f.dlc >= 2)
      cia402::decodeStatusword(getU16(f.data.data()));
    drive.handle(f, now, tx);
    drive.step(now, 0.01, tx);
    channel.handle(f, now);
    channel.update(now, tx);
    for (const Frame& o : tx)
      check(o.valid());
    tx.clear();
  }
}

}  // namespace fuzz
}  // namespace trolley

#endif  // TROLLEY_BASE_DRIVER_FUZZ_DECODERS_H
