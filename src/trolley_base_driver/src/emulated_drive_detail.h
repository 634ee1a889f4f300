#ifndef TROLLEY_BASE_DRIVER_SRC_EMULATED_DRIVE_DETAIL_H
#define TROLLEY_BASE_DRIVER_SRC_EMULATED_DRIVE_DETAIL_H

/// @file emulated_drive_detail.h
/// Helpers shared by the emulated drive's sources (emulated_drive.cpp, emulated_drive_od.cpp).

#include <cmath>
#include <cstdint>

#include "trolley_base_driver/drive_emulator.h"

namespace trolley
{
namespace base_driver
{
namespace detail
{
constexpr uint32_t kPdoInvalid = 0x80000000u;

inline double countsPerRadian(const EmulatedDriveParams& p)
{
  return p.counts_per_rev * p.gear_ratio / (2.0 * M_PI);
}

/// Bytes of a PDO mapping entry (its low byte is the length in bits).
inline uint8_t sizeOfBits(uint32_t mapping)
{
  return static_cast<uint8_t>((mapping & 0xFF) / 8);
}

/// `v` of `size` bytes as a signed value.
inline int32_t asSigned(uint32_t v, uint8_t size)
{
  if (size == 1)
    return static_cast<int8_t>(v & 0xFF);
  if (size == 2)
    return static_cast<int16_t>(v & 0xFFFF);
  return static_cast<int32_t>(v);
}
}  // namespace detail
}  // namespace base_driver
}  // namespace trolley

#endif  // TROLLEY_BASE_DRIVER_SRC_EMULATED_DRIVE_DETAIL_H
