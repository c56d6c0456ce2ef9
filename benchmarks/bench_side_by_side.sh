#!/usr/bin/env bash
# Timed script (not in ctest): two builds side by side in one run, interleaved (base, this, base, this,
# ... ROUNDS times), medians per build: the stage benchmarks (bench_kinematics, bench_tracker's millcell
# tracker and KDL's NR + pinv_nso solve, bench_post's C++ share per point and LIN formatting, bench_clsf's
# reader) in CPU time, and millcell-post end to end on the benchmark's raster (millcell-make-toolpath
# raster, default checks on) in CPU seconds (user + system, /usr/bin/time) with its peak memory: the median and the best
# run of each build, and the median of the rounds' ratios. On a shared machine compare the ratios of one
# run, not figures of different runs.
# Usage: benchmarks/bench_side_by_side.sh BASE_BUILD [THIS_BUILD] [ROUNDS] [POINTS]
set -euo pipefail
base=${1:?usage: bench_side_by_side.sh BASE_BUILD [THIS_BUILD] [ROUNDS] [POINTS]}
this=${2:-build}
rounds=${3:-3}
points=${4:-1000000}
work=$(mktemp -d)
raster=$work/raster.cls
trap 'rm -rf "$work"' EXIT
"$this/bin/millcell-make-toolpath" raster --points "$points" "$raster" >/dev/null

# stage LABEL BUILD: appends "LABEL BENCHMARK CPU_NS ITEMS_PER_S" lines (Google Benchmark CSV output).
stage() {
  local label=$1 build=$2 prog filter
  for spec in "bench_kinematics:." "bench_tracker:^BM_millcell_tracker/|^BM_kdl_nr_pinv_nso/" \
    "bench_post:^BM_krl_post_move|^BM_format_lin" "bench_clsf:^BM_ClsfReader/1000000"; do
    prog=${spec%%:*}
    filter=${spec#*:}
    "$build/bin/$prog" --benchmark_filter="$filter" --benchmark_format=csv 2>/dev/null |
      awk -F, -v l="$label" '/^name,/ { for (i = 1; i <= NF; ++i) col[$i] = i }
        /^"BM_/ {
        gsub(/"/, "", $1); ns = $4; u = $5; gsub(/"/, "", u)
        if (u == "us") ns *= 1e3; else if (u == "ms") ns *= 1e6; else if (u == "s") ns *= 1e9
        rate = $7 != "" ? $7 : ("\"points/s\"" in col ? $(col["\"points/s\""]) : 0)
        print l, $1, ns, (rate == "" ? 0 : rate) }' >>"$work/stages"
  done
}
# post LABEL BUILD: appends "LABEL CPU_S RSS_MB".
post() {
  local r u s m
  rm -rf "$work/out" && mkdir "$work/out"
  r=$( { /usr/bin/time -f '%U %S %M' "$2/bin/millcell-post" --quiet --out "$work/out" "$raster"; } 2>&1 >/dev/null |
    tail -1)
  [[ $r =~ ^[0-9.]+\ [0-9.]+\ [0-9]+$ ]] || { echo "bench_side_by_side.sh: $2/bin/millcell-post failed: $r" >&2; exit 1; }
  read -r u s m <<<"$r"
  awk -v l="$1" -v u="$u" -v s="$s" -v m="$m" 'BEGIN { print l, u + s, m / 1024 }' >>"$work/posts"
}
for ((i = 0; i < rounds; i++)); do
  for label in base this; do
    build=$base
    [ "$label" = this ] && build=$this
    stage "$label" "$build"
    post "$label" "$build"
  done
done

median() { sort -g | awk '{ v[NR] = $1 } END { print (NR % 2 ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2) }'; }
echo "base: $base; this: $this; $rounds rounds interleaved, medians; nproc $(nproc); $(lscpu | grep 'Model name' | sed 's/  */ /g')"
echo
echo "| benchmark | base CPU ns | this CPU ns | this / base | base items/s | this items/s |"
echo "|---|---|---|---|---|---|"
for name in $(awk '{ print $2 }' "$work/stages" | awk '!seen[$0]++'); do
  b=$(awk -v n="$name" '$1 == "base" && $2 == n { print $3 }' "$work/stages" | median)
  t=$(awk -v n="$name" '$1 == "this" && $2 == n { print $3 }' "$work/stages" | median)
  bi=$(awk -v n="$name" '$1 == "base" && $2 == n { print $4 }' "$work/stages" | median)
  ti=$(awk -v n="$name" '$1 == "this" && $2 == n { print $4 }' "$work/stages" | median)
  awk -v n="$name" -v b="$b" -v t="$t" -v bi="$bi" -v ti="$ti" \
    'BEGIN { printf "| %s | %.0f | %.0f | %.2f | %.0f | %.0f |\n", n, b, t, t / b, bi, ti }'
done
motions=$(grep -c '^GOTO' "$raster")
kdl=$(awk '$1 == "this" && $2 ~ /^BM_kdl_nr_pinv_nso\// { print $4 }' "$work/stages" | median)
echo
echo "millcell-post on the raster: $motions CL motions, default checks (collision, interpolation replay, axis speeds)"
echo
echo "| build | CPU s (median) | points per CPU s | CPU s (best) | points per CPU s (best) | peak RSS MB (max) | / KDL NR + pinv_nso ($(awk -v k="$kdl" 'BEGIN { printf "%.0f", k }') points/s) |"
echo "|---|---|---|---|---|---|---|"
for label in base this; do
  c=$(awk -v l="$label" '$1 == l { print $2 }' "$work/posts" | median)
  b=$(awk -v l="$label" '$1 == l { print $2 }' "$work/posts" | sort -g | head -1)
  r=$(awk -v l="$label" '$1 == l { print $3 }' "$work/posts" | sort -g | tail -1)
  awk -v l="$label" -v n="$motions" -v c="$c" -v b="$b" -v r="$r" -v k="$kdl" \
    'BEGIN { printf "| %s | %.2f | %.0f | %.2f | %.0f | %.1f | %.1fx |\n", l, c, n / c, b, n / b, r, n / c / k }'
done
# The ratio of each round's pair (this / base): the machine's drifts between rounds cancel.
echo
paste -d' ' <(awk '$1 == "base" { print $2 }' "$work/posts") <(awk '$1 == "this" { print $2 }' "$work/posts") |
  awk '{ print $2 / $1 }' >"$work/ratios"
echo "this / base per round: $(awk '{ printf "%.2f ", $1 }' "$work/ratios"); median \
  $(median <"$work/ratios" | awk '{ printf "%.2f", $1 }')"
echo
echo "CPU s per round (base this ...): $(awk '{ printf "%s %.2f  ", $1, $2 }' "$work/posts")"
