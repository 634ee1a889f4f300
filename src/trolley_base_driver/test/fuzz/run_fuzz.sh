#!/bin/sh
# Builds the frame/gateway decoder fuzz target with clang and runs it for N seconds.
#   test/fuzz/run_fuzz.sh [seconds=60] [workdir=/tmp/trolley_base_driver_fuzz]
# With clang's libFuzzer runtime (Debian: libclang-rt-14-dev) this is a coverage-guided libFuzzer
# run that grows a copy of the committed corpus; without it, the same target is linked to a
# replay driver (corpus + random/mutated inputs) under ASan/UBSan and the script says so.
set -eu
SECONDS_TO_RUN="${1:-60}"
WORK="${2:-/tmp/trolley_base_driver_fuzz}"
PKG="$(cd "$(dirname "$0")/../.." && pwd)"
CXX="${CXX:-clang++}"
command -v "$CXX" >/dev/null 2>&1 || { echo "run_fuzz.sh: $CXX not found (Debian: apt-get install clang)" >&2; exit 2; }
mkdir -p "$WORK/corpus"
cp -n "$PKG"/test/fuzz/corpus/* "$WORK/corpus/" 2>/dev/null || true
SRCS="$PKG/src/can_frame.cpp $PKG/src/loopback_transport.cpp $PKG/src/socket_transports.cpp $PKG/src/canopen.cpp \
      $PKG/src/cia402.cpp $PKG/src/kinematics.cpp $PKG/src/base_driver.cpp $PKG/src/drive_emulator.cpp \
      $PKG/src/fault_injection.cpp"
FLAGS="-std=c++17 -O1 -g -Wall -Wextra -Werror -I$PKG/include"
if echo 'extern "C" int LLVMFuzzerTestOneInput(const unsigned char*, unsigned long) { return 0; }' |
   "$CXX" -x c++ -fsanitize=fuzzer - -o "$WORK/probe" >/dev/null 2>&1; then
  echo "run_fuzz.sh: building libFuzzer target"
  # shellcheck disable=SC2086
  "$CXX" $FLAGS -fsanitize=fuzzer,address,undefined $SRCS "$PKG/test/fuzz/fuzz_decoders.cpp" -lpthread -o "$WORK/fuzz_decoders"
  exec "$WORK/fuzz_decoders" -max_total_time="$SECONDS_TO_RUN" -max_len=256 "$WORK/corpus"
else
  echo "run_fuzz.sh: clang cannot link -fsanitize=fuzzer (install libclang-rt-14-dev for coverage-guided fuzzing);" \
       "falling back to the replay driver under ASan/UBSan"
  SAN="-fsanitize=address,undefined"
  if ! echo 'int main(){}' | "$CXX" -x c++ $SAN - -o "$WORK/probe" >/dev/null 2>&1; then
    SAN=""
    echo "run_fuzz.sh: sanitizer runtimes missing too: building without sanitizers"
  fi
  # shellcheck disable=SC2086
  "$CXX" $FLAGS $SAN $SRCS "$PKG/test/fuzz/fuzz_decoders.cpp" "$PKG/test/fuzz/replay_main.cpp" -lpthread \
    -o "$WORK/fuzz_replay"
  exec "$WORK/fuzz_replay" "$SECONDS_TO_RUN" "$WORK/corpus"
fi
