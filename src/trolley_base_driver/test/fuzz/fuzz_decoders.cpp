// libFuzzer entry point (built only with clang, option TROLLEY_BASE_DRIVER_FUZZ; see run_fuzz.sh).
#include "fuzz_decoders.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
  trolley::fuzz::fuzzDecoders(data, size);
  return 0;
}
