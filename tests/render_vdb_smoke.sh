#!/usr/bin/env bash
# render_vdb_smoke.sh - render the shared smoke.vdb (and, optionally, more
# scenes) with a sanitized dcrender: each render must exit 0 and print no
# sanitizer report.
#
#   render_vdb_smoke.sh RESULTS_DIR SUITE DCRENDER DATA_DIR SCRATCH THREADS [SCENE...]
#
# Scenes are rendered on a 64 x 64 crop at 2 samples per pixel: sixteen
# 16 x 16 tiles, enough for every thread to take some.
set -u
results=$1 suite=$2 dcrender=$3 data=$4 scratch=$5 threads=$6; shift 6
mkdir -p "$results" "$scratch"
passed=0 failed=0
ok()  { passed=$((passed + 1)); echo "[       OK ] $1"; }
bad() { failed=$((failed + 1)); echo "[  FAILED  ] $1"; }

# render NAME SCENE ARGS...
render() {
    local name=$1 scene=$2; shift 2
    local log=$scratch/$name.stderr rc=0
    "$dcrender" "$scene" -o "$scratch/$name.exr" -t "$threads" -q "$@" 2> "$log" || rc=$?
    if [ "$rc" -ne 0 ]; then bad "$name: exit status $rc: $(head -c 3000 "$log")"
    elif grep -qE "ThreadSanitizer|AddressSanitizer|LeakSanitizer|runtime error" "$log"; then
        bad "$name: sanitizer report: $(head -c 3000 "$log")"
    elif [ ! -s "$scratch/$name.exr" ]; then bad "$name: no image"
    else ok "$name: rendered with -t $threads, no report"; fi
}

if [ ! -f "$data/smoke.vdb" ]; then
    bad "the shared data is missing: $data/smoke.vdb (set DC_DATA to the folder holding vdb/)"
else
    printf '{"camera": {"position": [-7, 40, 260], "look_at": [-7, 40, 0], "fov": 30},
 "film": {"width": 64, "height": 64, "samples": 2},
 "integrator": {"light_samples": 2, "max_bounces": 1},
 "lights": [{"type": "distant", "direction": [-0.6, -0.3, -0.74], "irradiance": 8},
            {"type": "point", "position": [80, 20, 60], "intensity": 20000}],
 "volumes": [{"shader": "vdb", "params": {"filename": "%s", "density_scale": 0.5, "g": 0.3}}]}' \
        "$(cd "$data" && pwd)/smoke.vdb" > "$scratch/smoke.json"
    render smoke "$scratch/smoke.json"
fi
for scene in "$@"; do
    render "$(basename "$scene" .json)" "$scene" --crop 96,48,160,112 --spp 2
done

echo "$suite $passed $failed 0" > "$results/$suite.result"
echo "$suite: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
