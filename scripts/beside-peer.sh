#!/usr/bin/env bash
# shadelab beside the wgpu peer on the peer's own workload (docs/benchmarks.md,
# "Beside the wgpu peer"): ROUNDS alternating rounds of the four frames the targets
# name — per fragment and per vertex, with and without readback — each round running
# shadelab's `sphere-blinn` (with its floor) and `wgpu-offscreen` back to back, the one
# that goes first changing from round to round. Prints, for each workload, the medians
# of the frame rates, of the rounds' ratios (with their range) and of shadelab's frame
# time over its floor's. On a machine whose speed drifts, only ratios taken within one
# round mean anything.
#
#   scripts/beside-peer.sh [ROUNDS]        (default 8; 1920 x 1080, 60 frames after 8)
#
# Environment: SHADELAB (the binary; default: target/release/shadelab, built first),
# PEER (the peer's binary; default: built from PEER_DIR into target/peer), PEER_DIR
# (default: ../shared/peers/wgpu-offscreen), SIZE, FRAMES, WARMUP, SHADINGS (default
# "phong gouraud"), OUTPUTS (default "none readback"), LOG (every run's figures, one
# line each; default: a temporary file, removed).
set -euo pipefail

rounds=${1:-8}
case $rounds in '' | *[!0-9]* | 0) echo "ROUNDS must be a whole number from 1, got '$rounds'" >&2; exit 2 ;; esac
root=$(cd "$(dirname "$0")/.." && pwd)
size=${SIZE:-1920x1080}
frames=${FRAMES:-60}
warmup=${WARMUP:-8}
shadings=${SHADINGS:-phong gouraud}
outputs=${OUTPUTS:-none readback}

if [ -z "${SHADELAB:-}" ]; then
    cargo build --release --quiet --manifest-path "$root/Cargo.toml"
    SHADELAB=$root/target/release/shadelab
fi
if [ -z "${PEER:-}" ]; then
    peer_dir=${PEER_DIR:-$root/../shared/peers/wgpu-offscreen}
    [ -f "$peer_dir/Cargo.toml" ] || { echo "no peer at $peer_dir: set PEER_DIR or PEER" >&2; exit 2; }
    CARGO_TARGET_DIR=$root/target/peer cargo build --release --quiet --locked \
        --manifest-path "$peer_dir/Cargo.toml"
    PEER=$root/target/peer/release/wgpu-offscreen
fi

scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
log=${LOG:-$scratch/runs.log}
: > "$log"

# One CSV field by its header name, the fields split at commas outside quotes (the
# device's name has one).
csv_field() {
    awk -v want="$2" '
        function split_csv(line, out,    n, i, c, field, quoted) {
            n = 0; field = ""; quoted = 0
            for (i = 1; i <= length(line); i++) {
                c = substr(line, i, 1)
                if (c == "\"") quoted = !quoted
                else if (c == "," && !quoted) { out[++n] = field; field = "" }
                else field = field c
            }
            out[++n] = field
            return n
        }
        NR == 1 { n = split_csv($0, head); for (i = 1; i <= n; i++) if (head[i] == want) col = i; next }
        NR == 2 && col { split_csv($0, row); print row[col] }
    ' "$1"
}

# Runs a command with its output kept; where it fails, shows the output's end and stops.
quietly() {
    "$@" > "$scratch/out" 2>&1 || { tail -n 20 "$scratch/out" >&2; echo "failed: $*" >&2; exit 1; }
}

run_shadelab() { # shading output
    local csv=$scratch/shadelab.csv
    quietly "$SHADELAB" bench -b "sphere-blinn:shading=$1:output=$2" -s "$size" \
        --frames-in-flight 2 --frames "$frames" --warmup "$warmup" --csv "$csv"
    echo "shadelab $1-$2 $(csv_field "$csv" fps) $(csv_field "$csv" floor_frame_ratio)" >> "$log"
}

run_peer() { # shading output
    local readback=()
    [ "$2" = readback ] && readback=(--readback)
    quietly "$PEER" --size "$size" --shading "$1" "${readback[@]}" --frames "$frames" \
        --warmup "$warmup"
    echo "peer $1-$2 $(sed -n 's/.*"fps":\([0-9.]*\).*/\1/p' "$scratch/out") -" >> "$log"
}

for round in $(seq 1 "$rounds"); do
    for shading in $shadings; do
        for output in $outputs; do
            if [ $((round % 2)) -eq 1 ]; then
                run_shadelab "$shading" "$output"
                run_peer "$shading" "$output"
            else
                run_peer "$shading" "$output"
                run_shadelab "$shading" "$output"
            fi
        done
    done
    echo "round $round of $rounds done" >&2
done

median() { sort -g | awk '{ v[NR] = $1 } END { if (NR) print (NR % 2 ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2) }'; }

echo "$size, $frames frames after $warmup, 2 in flight, $rounds rounds; medians (ratio: of the rounds' ratios)"
printf '%-18s %14s %10s %22s %8s\n' workload "shadelab fps" "peer fps" "shadelab/peer" "xfloor"
for shading in $shadings; do
    for output in $outputs; do
        key=$shading-$output
        ours=$(awk -v k="$key" '$1 == "shadelab" && $2 == k { print $3 }' "$log")
        theirs=$(awk -v k="$key" '$1 == "peer" && $2 == k { print $3 }' "$log")
        ratios=$(paste -d' ' <(echo "$ours") <(echo "$theirs") | awk '$1 && $2 { print $1 / $2 }')
        range=$(echo "$ratios" | sort -g | awk 'NR == 1 { lo = $1 } { hi = $1 } END { printf "%.2f-%.2f", lo, hi }')
        printf '%-18s %14.1f %10.1f %13.2fx (%s) %8.2f\n' "$key" \
            "$(echo "$ours" | median)" "$(echo "$theirs" | median)" "$(echo "$ratios" | median)" "$range" \
            "$(awk -v k="$key" '$1 == "shadelab" && $2 == k { print $4 }' "$log" | median)"
    done
done
