#!/usr/bin/env bash
# The house style, checked (what CI runs, tools/test.sh): every C++ file as clang-format formats
# it (.clang-format), and clang-tidy's checks (.clang-tidy) on lib/ against the main build's
# compile_commands.json. (shellcheck on every script is ctest `shellcheck`.)
#
#   tools/style.sh          # check; exits 1 naming what is off
#   tools/style.sh --fix    # rewrite the C++ files in the house format
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${LSLAM_BUILD_DIR:-$root/build}
cd "$root"
mapfile -t cpp < <(git ls-files '*.cc' '*.h')
if [ "${1:-}" = "--fix" ]; then
  clang-format-14 -i "${cpp[@]}"
  exit 0
fi
clang-format-14 --dry-run -Werror "${cpp[@]}" || {
  echo "style: the files above are not clang-format's (tools/style.sh --fix)" >&2; exit 1; }
[ -f "$build/compile_commands.json" ] || { echo "style: $build/compile_commands.json missing: build first" >&2; exit 2; }
# lib/ has no libtorch headers, so each file parses in seconds; the checks are .clang-tidy's.
git ls-files 'lib/*.cc' | xargs -P "$(nproc)" -n 8 clang-tidy-14 -p "$build" --quiet 2> >(grep -v "warnings generated" >&2)
echo "style: clang-format and clang-tidy (lib/) clean (${#cpp[@]} C++ files)"
