#!/usr/bin/env bash
# make_vdb_seeds.sh - seeds of the fuzz_vdb harness, made at test time and
# never committed: small grids baked by dcbake (homogeneous and noise, a few
# resolutions), their truncations and bit flips, and truncations and bit
# flips of the first 16 KiB of each shared .vdb file (whole files are too
# large to fuzz quickly).
#
#   make_vdb_seeds.sh DATA_DIR DCBAKE NOISE_SO OUT_DIR
set -eu
data=$1 dcbake=$2 noise=$3 out=$4
rm -rf "$out"; mkdir -p "$out"
if ! ls "$data"/*.vdb > /dev/null 2>&1; then
    echo "make_vdb_seeds: no .vdb files in $data (set DC_DATA to the folder holding vdb/)" >&2
    exit 1
fi
bake=$out/.bake; mkdir -p "$bake"
"$dcbake" --shader homogeneous --resolution 4 -o "$bake/homogeneous4.vdb" > /dev/null
"$dcbake" --plugin "$noise" --shader noise --param octaves=2 --resolution 8 -o "$bake/noise8.vdb" > /dev/null
"$dcbake" --plugin "$noise" --shader noise --param octaves=3 --resolution 16 -o "$bake/noise16.vdb" > /dev/null
for f in "$data"/*.vdb; do head -c 16384 "$f" > "$bake/head-$(basename "$f")"; done
# flip FILE OFFSET BIT OUT
flip() {
    cp "$1" "$4"
    local byte; byte=$(od -An -tu1 -j "$2" -N1 "$1" | tr -d ' ')
    printf "$(printf '\\%03o' $((byte ^ (1 << $3))))" | dd of="$4" bs=1 seek="$2" conv=notrunc status=none
}
n=0
for f in "$bake"/*.vdb; do
    name=$(basename "$f" .vdb); size=$(stat -c %s "$f")
    cp "$f" "$out/$name.vdb"
    for cut in 8 64 200 300 $((size / 3)) $((size / 2)) $((size - 1)); do
        [ "$cut" -lt "$size" ] && [ "$cut" -gt 0 ] && head -c "$cut" "$f" > "$out/$name-cut$cut.vdb"
    done
    for i in $(seq 1 12); do
        off=$(( (i * 2654435761 + size) % (size < 1024 ? size : 1024) )); bit=$((i % 8))
        flip "$f" "$off" "$bit" "$out/$name-flip$off.$bit.vdb"; n=$((n + 1))
    done
done
rm -rf "$bake"
echo "make_vdb_seeds: $(ls "$out" | wc -l) seeds in $out"
