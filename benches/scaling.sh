#!/bin/sh
# The scaling table of BENCHMARKS.md: `shadelab bench` (one thread, median of N runs) on the
# gold sphere of benches/scenes/gold-sphere-1024.toml, first at canvas sizes 256² … 4096²
# (64 × 128 cells), then at 1024² with meshes of about 1 k … 1 M triangles. Prints Markdown
# rows: milliseconds per frame, the rasterize stage, and nanoseconds and cycles (at the
# clock /proc/cpuinfo reports) per canvas pixel and per mesh triangle.
#
#   cargo build --release && sh benches/scaling.sh [RUNS]
set -eu
runs=${1:-15}
bin=${SHADELAB:-target/release/shadelab}
scene=benches/scenes/gold-sphere-1024.toml
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mhz=$(awk -F: '/cpu MHz/ { print $2; exit }' /proc/cpuinfo)

# bench FILE: "total rasterize" in ms (medians).
bench() {
    "$bin" bench "$1" --threads 1 --runs "$runs" |
        awk '/^rasterize/ { r = $2 } /^total:/ { t = $2 } END { print t, r }'
}

# scene SIZE STACKS MODE: a variant of the benchmark scene.
scene() {
    out="$work/$3-$1-$2.toml"
    sed -e "s/^width = .*/width = $1/" -e "s/^height = .*/height = $1/" \
        -e "s/stacks = 64, slices = 128/stacks = $2, slices = $(($2 * 2))/" \
        -e "s/^shading = .*/shading = \"$3\"/" "$scene" >"$out"
    echo "$out"
}

echo "| mode | canvas | frame (ms) | rasterize (ms) | ns / pixel | cycles / pixel |"
echo "|---|---:|---:|---:|---:|---:|"
for mode in flat gouraud phong; do
    for size in 256 512 1024 2048 4096; do
        set -- $(bench "$(scene "$size" 64 "$mode")")
        awk -v m="$mode" -v s="$size" -v t="$1" -v r="$2" -v f="$mhz" 'BEGIN {
            p = s * s; printf "| %s | %d² | %.2f | %.2f | %.2f | %.1f |\n",
            m, s, t, r, t * 1e6 / p, t * 1e3 * f / p }'
    done
done
echo
echo "| mode | mesh triangles | frame (ms) | rasterize (ms) | ns / triangle | cycles / triangle |"
echo "|---|---:|---:|---:|---:|---:|"
for mode in flat gouraud phong; do
    # A sphere of s stacks and 2s slices has 4s² − 4s triangles.
    for stacks in 16 50 158 500; do
        set -- $(bench "$(scene 1024 "$stacks" "$mode")")
        awk -v m="$mode" -v s="$stacks" -v t="$1" -v r="$2" -v f="$mhz" 'BEGIN {
            n = 4 * s * s - 4 * s; printf "| %s | %d | %.2f | %.2f | %.1f | %.0f |\n",
            m, n, t, r, t * 1e6 / n, t * 1e3 * f / n }'
    done
done
