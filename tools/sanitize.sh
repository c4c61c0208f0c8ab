#!/usr/bin/env bash
# The project under gcc's sanitizers (what CI runs after the suite, tools/test.sh):
#
#   tools/sanitize.sh address   # the suite under AddressSanitizer + UBSan (build-asan/; CI runs it)
#   tools/sanitize.sh address -L unit   # its unit half only (a developer's quick run)
#   tools/sanitize.sh thread    # the multi-threaded parts under ThreadSanitizer (build-tsan/):
#                               # one flight reader shared by many threads, two Gloo ranks in one
#                               # process, a training whose batches are sampled on another thread
#
# Dependencies (libtorch, libhdf5, OpenCV) are not instrumented; errors in the project's code stop
# the test with a report (-fno-sanitize-recover). Extra arguments go to ctest (e.g. -R FlightTest).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
mode=${1:-}
case "$mode" in
  address) build=${LSLAM_ASAN_BUILD_DIR:-$root/build-asan}; flags=address,undefined ;;
  thread) build=${LSLAM_TSAN_BUILD_DIR:-$root/build-tsan}; flags=thread ;;
  *) echo "usage: tools/sanitize.sh address|thread [ctest arguments]" >&2; exit 2 ;;
esac
shift

if [ ! -f "$build/build.ninja" ]; then
  # Warnings are the main build's job (-Werror in CI): the sanitizers' instrumentation makes gcc 12
  # report -Wmaybe-uninitialized where the plain build does not (43 here, in std::function's and
  # c10's headers).
  # -O2 with line tables (-g1, CMakeLists.txt): a libtorch file compiles no slower than at -O1
  # (20.9 s against 20.8 s here), the instrumented loops run optimised, and reports have file:line.
  cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release "-DCMAKE_CXX_FLAGS_RELEASE=-O2 -DNDEBUG" \
        "-DLSLAM_SANITIZE=$flags" -DLSLAM_WERROR=OFF > /dev/null
fi
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
export LSAN_OPTIONS=suppressions=$root/tools/sanitize/lsan.supp
export TSAN_OPTIONS="suppressions=$root/tools/sanitize/tsan.supp halt_on_error=1"
cd "$build"
if [ "$mode" = address ]; then
  cmake --build . --parallel "$(nproc)"
  # Not FlightTest.DamageThatCrashes*: it damages a heap libhdf5 then frees, and asserts that
  # glibc's abort (or the SIGSEGV) in the child process becomes one message; ASan's allocator
  # catches the bad free itself and exits 1 instead, so it would fail for the sanitizer's sake.
  # Of TrainerTest's real trainings (41 % of the suite's time under ASan, nearly all of it inside
  # uninstrumented libtorch) only the smoke run, to keep CI within its 90 minutes; the trainer's
  # own code is also under ASan through its unit tests (free energy, networks, checkpoints, ...).
  smoke='TrainerTest\.SmokeRunLearnsAndExportsAWorkingModel'
  ctest --output-on-failure --parallel "$(nproc)" --timeout 1800 \
        -E '^(FlightTest\.DamageThatCrashesLibhdf5IsAnErrorNotACrash|TrainerTest\..*)$' "$@"
  ctest --output-on-failure --timeout 1800 -R "^$smoke\$" "$@"  # none under -L unit
else
  cmake --build . --parallel "$(nproc)" --target flight_test distributed_test trainer_test lslam-train lslam-synth
  ctest --output-on-failure --parallel "$(nproc)" --timeout 1800 \
        -R '^(FlightTest\.OneReaderServesManyThreads|DistributedTest\..*|TrainerTest\.SmokeRunLearnsAndExportsAWorkingModel)$' "$@"
fi
