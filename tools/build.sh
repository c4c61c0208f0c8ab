#!/usr/bin/env bash
# Set-up shared by the quick-start commands: install the Debian packages (idempotent),
# configure (Release, Ninja, ccache) and build everything into ${LSLAM_BUILD_DIR:-build}.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${LSLAM_BUILD_DIR:-$root/build}

"$root/tools/install-deps.sh"
if [ ! -f "$build/build.ninja" ]; then
  cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release
fi
# LSLAM_WERROR=ON (CI, tools/test.sh): warnings in the project's own code fail the build.
[ -z "${LSLAM_WERROR:-}" ] || cmake -S "$root" -B "$build" "-DLSLAM_WERROR=$LSLAM_WERROR" > /dev/null
cmake --build "$build" --parallel "$(nproc)"
