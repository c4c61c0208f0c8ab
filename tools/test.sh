#!/usr/bin/env bash
# Quick start, command 2: set up, build, check the house style (tools/style.sh: clang-format,
# clang-tidy), run the whole test suite (the numeric tests twice: the second time with oneDNN
# limited to AVX2), each libFuzzer target for 30 s (tools/fuzz.sh), then the suite again under
# AddressSanitizer + UBSan and the multi-threaded parts under ThreadSanitizer
# (tools/sanitize.sh); what CI runs. LSLAM_SANITIZE=0 skips the sanitizer builds (a developer's
# quicker run).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${LSLAM_BUILD_DIR:-$root/build}

"$root/tools/build.sh"   # LSLAM_WERROR=ON in the environment (CI) makes our own warnings errors
LSLAM_BUILD_DIR="$build" "$root/tools/style.sh"
(cd "$build" && ctest --output-on-failure --parallel "$(nproc)" --timeout 900)
# oneDNN picks its kernels per CPU (AVX-512 where there is one): the posterior's and the trainer's
# numeric tests once more with it limited to AVX2, as on the other CPUs this runs on
# (docs/robustness.md, "Numeric bounds").
(cd "$build" && DNNL_MAX_CPU_ISA=AVX2 ONEDNN_MAX_CPU_ISA=AVX2 ctest --output-on-failure --parallel "$(nproc)" \
  --timeout 900 -R '^(NativeStepCheck|PosteriorFilter|Export|Trainer|Checkpoint|FreeEnergy|Networks|ComputeFormat|Distributed)Test\.')
LSLAM_BUILD_DIR="$build" "$root/tools/fuzz.sh" --seconds "${LSLAM_FUZZ_SECONDS:-30}"
if [ "${LSLAM_SANITIZE:-1}" != 0 ]; then
  "$root/tools/sanitize.sh" address
  "$root/tools/sanitize.sh" thread
fi
