#!/bin/sh
# The soak (docs/soak.md): in release mode, `shadelab render --frames 10000` at 64x64
# to PNG files in a temporary folder, then a 10,000-frame bench scene
# (offscreen:output=png, read back and encoded), both sampling resident memory, open
# file descriptors and gpu-allocator's allocations every 100 frames (--resource-log).
# For each series it prints the figures at frames 1,000 and 10,000 and the least and
# the most between them, and exits 1 when allocations, allocated bytes or open fds
# grow between those frames at all, or resident memory by more than 2 MiB.
#
#   nice -n 10 scripts/soak.sh            # about 3 minutes on lavapipe, 2 cores
#   SOAK_FRAMES=2000 SOAK_FROM=200 scripts/soak.sh   # a shorter one
#
# Settings (environment): SOAK_FRAMES (10000), SOAK_FROM (1000), SOAK_SIZE (64x64),
# SOAK_EVERY (100), SOAK_RSS_TOLERANCE_KIB (2048), SOAK_KEEP=DIR to keep the CSVs
# there. LP_NUM_THREADS (lavapipe's threads) is 1 unless set.
set -eu

FRAMES=${SOAK_FRAMES:-10000}
FROM=${SOAK_FROM:-1000}
SIZE=${SOAK_SIZE:-64x64}
EVERY=${SOAK_EVERY:-100}
RSS_TOLERANCE_KIB=${SOAK_RSS_TOLERANCE_KIB:-2048}
export LP_NUM_THREADS="${LP_NUM_THREADS:-1}"

if [ $((FROM % EVERY)) -ne 0 ] || [ $((FRAMES % EVERY)) -ne 0 ] || [ "$FROM" -ge "$FRAMES" ]; then
    echo "soak: SOAK_FROM ($FROM) must be below SOAK_FRAMES ($FRAMES), both multiples of SOAK_EVERY ($EVERY)" >&2
    exit 2
fi

cd "$(dirname "$0")/.."
cargo build --release --quiet
shadelab=$PWD/target/release/shadelab

work=$(mktemp -d "${TMPDIR:-/tmp}/shadelab-soak.XXXXXX")
trap 'rm -rf "$work"' EXIT
trap 'exit 130' INT
trap 'exit 143' TERM
mkdir "$work/frames"
# The pipeline cache goes to the temporary folder too: nothing is left in ~/.cache.
export XDG_CACHE_HOME="$work/cache"

run() {
    echo "+ $*" | sed "s|$work|\$TMP|g"
    "$@"
}

run "$shadelab" render --frames "$FRAMES" --size "$SIZE" --out "$work/frames/soak.png" \
    --resource-log "$work/render.csv" --resource-every "$EVERY"
rm -r "$work/frames"
run "$shadelab" bench -b offscreen:output=png -s "$SIZE" --frames "$FRAMES" --no-floor \
    --resource-log "$work/bench.csv" --resource-every "$EVERY"

if [ -n "${SOAK_KEEP:-}" ]; then
    mkdir -p "$SOAK_KEEP"
    cp "$work/render.csv" "$work/bench.csv" "$SOAK_KEEP/"
fi

# Prints each figure of `series` in the CSV at frames FROM and FRAMES with the min and
# max between them; exits 1 when one grew beyond its tolerance.
check() {
    awk -F, -v series="$2" -v from="$FROM" -v to="$FRAMES" -v rss_tol="$RSS_TOLERANCE_KIB" '
        NR == 1 {
            for (i = 1; i <= NF; i++) column[$i] = i
            n = split("resident_kib open_fds allocations allocated_bytes", names, " ")
            next
        }
        $column["series"] == series && $column["frame"] + 0 >= from && $column["frame"] + 0 <= to {
            frame = $column["frame"] + 0
            for (k = 1; k <= n; k++) {
                v = $column[names[k]]
                if (v == "") { missing[k] = 1; continue }
                v += 0
                if (!(k in min) || v < min[k]) min[k] = v
                if (!(k in max) || v > max[k]) max[k] = v
                if (frame == from) first[k] = v
                if (frame == to) last[k] = v
            }
        }
        END {
            printf "%s, frames %d to %d:\n", series, from, to
            printf "  %-16s %14s %14s %14s %14s %8s\n", "", "at " from, "at " to, "min", "max", "growth"
            failed = 0
            for (k = 1; k <= n; k++) {
                name = names[k]
                if (k in missing) { printf "  %-16s unavailable (no /proc on this system)\n", name; continue }
                if (!(k in first) || !(k in last)) {
                    printf "  %-16s not sampled at frame %d and %d\n", name, from, to
                    failed = 1
                    continue
                }
                growth = last[k] - first[k]
                tolerance = name == "resident_kib" ? rss_tol : 0
                verdict = growth > tolerance ? "GROWS (tolerance " tolerance ")" : "flat"
                if (growth > tolerance) failed = 1
                printf "  %-16s %14d %14d %14d %14d %+8d  %s\n", name, first[k], last[k], min[k], max[k], growth, verdict
            }
            exit failed
        }' "$1"
}

status=0
check "$work/render.csv" render || status=1
check "$work/bench.csv" offscreen:output=png || status=1
if [ "$status" -ne 0 ]; then
    echo "soak: FAILED: a figure grows between frames $FROM and $FRAMES" >&2
else
    echo "soak: flat from frame $FROM to frame $FRAMES"
fi
exit "$status"
