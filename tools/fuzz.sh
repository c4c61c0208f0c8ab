#!/usr/bin/env bash
# Builds the libFuzzer targets (tests/fuzz) with clang, AddressSanitizer and UBSan into
# ${LSLAM_FUZZ_BUILD_DIR:-build-fuzz}, seeds each from the test fixtures, and runs each target
# for SECONDS; fails on the first finding (crash, leak, timeout, an undocumented exception).
#
#   tools/fuzz.sh                   # 30 s per target (what CI runs)
#   tools/fuzz.sh --seconds 600     # a developer's run: 10 minutes per target
#   tools/fuzz.sh --only config     # one target
#
# The seeds need lslam-synth and lslam-run from the main build (${LSLAM_BUILD_DIR:-build}).
# Findings are kept in build-fuzz/findings/; rerun one with build-fuzz/tests/fuzz/T_fuzz FILE.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${LSLAM_FUZZ_BUILD_DIR:-$root/build-fuzz}
apps=${LSLAM_BUILD_DIR:-$root/build}/apps
seconds=30
only=""
while [ $# -gt 0 ]; do
  case "$1" in
    --seconds) seconds=$2; shift 2 ;;
    --only) only=$2; shift 2 ;;
    *) echo "usage: tools/fuzz.sh [--seconds N] [--only TARGET]" >&2; exit 2 ;;
  esac
done
for app in lslam-synth lslam-run; do
  [ -x "$apps/$app" ] || { echo "fuzz: $apps/$app missing: build the project first (tools/build.sh)" >&2; exit 2; }
done

mkdir -p "$build"
if [ ! -f "$build/build.ninja" ]; then
  cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++-14 \
        -DLSLAM_FUZZ=ON > "$build/configure.log" 2>&1 || { cat "$build/configure.log" >&2; exit 1; }
fi
cmake --build "$build" --parallel "$(nproc)" > "$build/build.log" 2>&1 || { tail -40 "$build/build.log" >&2; exit 1; }

# Seeds: small real instances of each input.
seeds=$build/seeds
rm -rf "$seeds"
mkdir -p "$seeds"/{flight_reader,config,map_reader,odometry_csv,model_metadata,ulog,rosbag}
"$apps/lslam-synth" --log-level warn --preset tiny --set frames=4 --set camera.width=16 --set camera.height=12 \
  --out "$seeds/flight_reader/tiny.h5"
"$apps/lslam-run" --log-level warn --view-cells template --flight "$seeds/flight_reader/tiny.h5" --out "$seeds/run"
cp "$seeds/run/map.json" "$seeds/map_reader/"
cp "$seeds/run/config.json" "$seeds/config/run-resolved.json"
for app in run synth eval; do
  for f in "$root/configs/$app"/*.json; do cp "$f" "$seeds/config/$app-$(basename "$f")"; done
done
rm -rf "$seeds/run"
printf '\003x,y,yaw,timestamp\n0,0,0,0.0\n0.1,0,0.05,0.1\n0.2,0.01,0.1,0.2\n' > "$seeds/odometry_csv/poses.csv"
printf '\002frame,vx,vy,vyaw\n0,0.5,0,0.1\n1,0.5,0,0.1\n' > "$seeds/odometry_csv/velocities.csv"
/usr/bin/python3 - "$root/data/models/lab/model.pt" "$seeds/model_metadata/metadata.json" <<'EOF'
import sys, zipfile
z = zipfile.ZipFile(sys.argv[1])
name = next(n for n in z.namelist() if n.endswith("extra/metadata.json"))
open(sys.argv[2], "wb").write(z.read(name))
EOF

# A minimal ULog (header, flag bits, a format, a subscription, two data messages) and small bags
# of three messages in each chunk compression, written here; the real PX4 sample too where it is.
/usr/bin/python3 - "$seeds/ulog/minimal.ulg" <<'PY'
import struct, sys
def msg(t, body): return struct.pack("<HB", len(body), ord(t)) + body
fmt = b"vehicle_local_position:uint64_t timestamp;float x;float y;float z;float heading;uint8_t xy_reset_counter;uint8_t[3] _padding0;"
out = b"ULog\x01\x12\x35\x01" + struct.pack("<Q", 1000) + msg("B", bytes(40)) + msg("F", fmt)
out += msg("A", struct.pack("<BH", 0, 0) + b"vehicle_local_position")
for k in range(2):
    out += msg("D", struct.pack("<H", 0) + struct.pack("<Q4fB3x", 2000 + 1000 * k, 1.0, 2.0, -0.5, 0.1, k))
open(sys.argv[1], "wb").write(out)
PY
sample=$root/../shared/data/real/px4/sample_log_small.ulg
if [ -f "$sample" ]; then cp "$sample" "$seeds/ulog/"; fi
/usr/bin/python3 - "$seeds/rosbag" <<'PY' || echo "fuzz: rosbag starts without seeds (no python3-rosbag)"
import sys, rosbag, rospy
from geometry_msgs.msg import PoseStamped
for c in ("none", "bz2", "lz4"):
    with rosbag.Bag(f"{sys.argv[1]}/{c}.bag", "w", compression=c) as bag:
        for i in range(3):
            p = PoseStamped()
            p.header.stamp = rospy.Time(100 + i)
            bag.write("/pose", p, p.header.stamp)
PY

mkdir -p "$build/findings" "$build/corpus"
status=0
for target in flight_reader config map_reader odometry_csv model_metadata ulog rosbag; do
  [ -z "$only" ] || [ "$only" = "$target" ] || continue
  corpus=$build/corpus/$target
  mkdir -p "$corpus"
  log=$build/$target.log
  set +e
  LSAN_OPTIONS=suppressions=$root/tests/fuzz/lsan.supp:print_suppressions=0 "$build/tests/fuzz/${target}_fuzz" -max_total_time="$seconds" -timeout=20 -rss_limit_mb=4096 -max_len=1048576 \
    -print_final_stats=1 -artifact_prefix="$build/findings/$target-" "$corpus" "$seeds/$target" > "$log" 2>&1
  rc=$?
  set -e
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo "?")
  rate=$(grep -o 'stat::average_exec_per_sec: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo "?")
  if [ $rc -eq 0 ]; then
    echo "fuzz: $target: no finding in ${seconds} s ($runs runs, $rate runs/s)"
  else
    echo "fuzz: $target: FINDING (exit $rc), the input is in $build/findings/; log: $log" >&2
    grep -m1 -A25 'ERROR: \|==ERROR\|runtime error\|deadly signal\|uncaught exception\|terminate called' "$log" >&2 || tail -30 "$log" >&2
    status=1
  fi
done
exit $status
