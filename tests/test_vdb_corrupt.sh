#!/usr/bin/env bash
# test_vdb_corrupt.sh - truncated and corrupt copies of the shared VDB data,
# made here (never committed), rendered through dcrender and vdb.so: every
# truncation fails with a message naming the file, no corruption crashes or
# makes the loader allocate hundreds of megabytes, the intact file renders.
#
#   test_vdb_corrupt.sh RESULTS_DIR DCRENDER DATA_DIR SCRATCH_DIR
set -u
results=$1 dcrender=$2 data=$3 scratch=$4
suite=vdb-corrupt
rm -rf "$scratch"; mkdir -p "$scratch" "$results"
# Absolute: the scene names the files, and its paths are relative to its folder.
scratch=$(cd "$scratch" && pwd)
[ -d "$data" ] && data=$(cd "$data" && pwd)
passed=0 failed=0
ok()  { passed=$((passed + 1)); echo "[       OK ] $1"; }
bad() { failed=$((failed + 1)); echo "[  FAILED  ] $1"; }
finish() {
    echo "$suite $passed $failed 0" > "$results/$suite.result"
    echo "$suite: $passed passed, $failed failed"
    [ "$failed" -eq 0 ]; exit
}
smoke=$data/smoke.vdb
if [ ! -f "$smoke" ]; then
    bad "the shared data is missing: $smoke (set DC_DATA to the folder holding vdb/)"; finish
fi
if [ ! -x /usr/bin/time ]; then bad "/usr/bin/time is missing (Debian package time): run 'make deps'"; finish; fi

# scene FILE: a small render of one vdb volume read from FILE.
scene() {
    printf '{"camera": {"position": [-7, 40, 260], "look_at": [-7, 40, 0], "fov": 30},
 "film": {"width": 12, "height": 16},
 "lights": [{"type": "distant", "direction": [-0.6, -0.3, -0.74], "irradiance": 8}],
 "volumes": [{"shader": "vdb", "params": {"filename": "%s", "density_scale": 0.5}}]}' "$1" \
        > "$scratch/scene.json"
}
# render FILE: sets rc, peak (KiB) and msg.
render() {
    scene "$1"
    rc=0
    /usr/bin/time -f '%M' -o "$scratch/peak" "$dcrender" "$scratch/scene.json" -o "$scratch/out.exr" \
        -q -t 1 2> "$scratch/stderr" || rc=$?
    peak=$(tail -1 "$scratch/peak" | tr -cd 0-9); peak=${peak:-0}
    msg=$(head -c 400 "$scratch/stderr")
    rm -f "$scratch/out.exr"
}

render "$smoke"
[ "$rc" -eq 0 ] && ok "intact smoke.vdb renders (peak $((peak / 1024)) MiB)" || bad "intact smoke.vdb: rc $rc: $msg"
base=$peak

# Truncations: the header, then 32 cuts from 12,000 bytes to one byte short.
size=$(stat -c %s "$smoke")
cuts="0 8 100 300 1000 1000000"
for i in $(seq 0 31); do cuts="$cuts $((12000 + (size - 1 - 12000) * i / 31))"; done
cut=$scratch/cut.vdb
for n in $cuts; do
    head -c "$n" "$smoke" > "$cut"
    render "$cut"
    if [ "$rc" -eq 1 ] && grep -qF "'$cut'" "$scratch/stderr" && grep -qE "truncated|corrupt|not a readable VDB" "$scratch/stderr"; then
        ok "cut at $n bytes: ${msg##*init failed: }"
    else bad "cut at $n bytes: rc $rc (want 1 and a message naming the file): $msg"; fi
done

# Corruption: bit flips (a fixed sequence) in the header and descriptor, in
# the first 4 KiB and anywhere, and a 300-byte file whose first grid name
# claims 400 MB. No crash (exit 0 or 1 only), no large allocation.
flip=$scratch/flip.vdb
flips=$(awk -v size="$size" 'BEGIN { srand(15); for (i = 0; i < 40; ++i) {
    off = (i % 2) ? int(rand() * 4096) : int(rand() * size); printf "%d:%d ", off, int(rand() * 8) } }')
for f in $flips; do
    off=${f%:*} bit=${f#*:}
    cp "$smoke" "$flip"
    byte=$(od -An -tu1 -j "$off" -N1 "$smoke" | tr -d ' ')
    printf "$(printf '\\%03o' $((byte ^ (1 << bit))))" | dd of="$flip" bs=1 seek="$off" conv=notrunc status=none
    render "$flip"
    if [ "$rc" -gt 1 ]; then bad "bit $bit of byte $off flipped: rc $rc: $msg"
    elif [ "$peak" -gt $((base + 200 * 1024)) ]; then bad "bit $bit of byte $off flipped: peak $((peak / 1024)) MiB"
    elif [ "$rc" -eq 1 ] && ! grep -qF "'$flip'" "$scratch/stderr"; then bad "bit $bit of byte $off flipped: message does not name the file: $msg"
    else ok "bit $bit of byte $off flipped: rc $rc${msg:+: ${msg##*init failed: }}"; fi
done
# The first descriptor's name length sits after the header and the file
# metadata; find it as the 4 bytes before the first "density".
at=$(grep -boa density "$smoke" | head -1 | cut -d: -f1)
head -c 300 "$smoke" > "$flip"
printf '\x00\x00\x00\x18' | dd of="$flip" bs=1 seek=$((at - 4)) conv=notrunc status=none
render "$flip"
if [ "$rc" -eq 1 ] && [ "$peak" -lt $((base + 64 * 1024)) ] && grep -qF "'$flip'" "$scratch/stderr"; then
    ok "300-byte file with a 400 MB name: peak $((peak / 1024)) MiB: ${msg##*init failed: }"
else bad "300-byte file with a 400 MB name: rc $rc, peak $((peak / 1024)) MiB: $msg"; fi
finish
