#!/usr/bin/env bash
# Regenerates the runs of docs/validation.md §7 (flow test) into OUT (default out/flow-tables).
# Each run writes OUT/<name>/summary.json. Roughly 4 hours on 2 cores (the 2 mm runs dominate;
# the three 2 mm runs past the stop alone take 2-3 hours).
set -euo pipefail
BIN=${BIN:-target/release/slurry-mps}
OUT=${1:-out/flow-tables}
mkdir -p "$OUT"
run() { name=$1; shift; echo "== $name"; "$BIN" flow "$@" --quiet --out "$OUT/$name"; }
for l0 in 4 3 2; do for ty in 5 10 15; do
  run "rc_${ty}_${l0}" --yield-stress "$ty" --plastic-viscosity 1 --particle-size "$l0"
done; done
run rc_20_5 --yield-stress 20 --plastic-viscosity 1 --particle-size 5
run rc_20_3 --yield-stress 20 --plastic-viscosity 1 --particle-size 3
for gc in 0.01 0.5; do
  run "gc_$gc" --yield-stress 10 --plastic-viscosity 1 --critical-shear-rate "$gc" --particle-size 4
done
run full_20_5 --yield-stress 20 --plastic-viscosity 1 --particle-size 5 --symmetry full
# Paper comparison (Table 8 parameters), 3 mm.
for c in Case-1 Case-2; do for a in 0 30 60; do
  run "t8_${c}_${a}" --case "$c" --age "$a" --particle-size 3
done; done
# Paper comparison at the paper's 2 mm (issue 3 item 5), about 40 minutes.
for c in Case-1 Case-2; do for a in 0 30 60; do
  run "t8_${c}_${a}_2mm" --case "$c" --age "$a" --particle-size 2
done; done
# Strict stop rule: tau_y = 5 Pa at 1.5 mm and the eta-dependence at 3 mm (docs/validation.md §7a).
run rc_5_1.5 --yield-stress 5 --plastic-viscosity 1 --particle-size 1.5
for ty in 5 15; do for eta in 0.3 1 3; do
  run "strict_${ty}_eta${eta}" --yield-stress "$ty" --plastic-viscosity "$eta" --particle-size 3 --config examples/flow-strict-stop.toml
done; done
# 2-D heap (tau_y = 10 Pa): the eta-dependence and the slow approach (docs/validation.md §7a).
for eta in 0.3 1 3; do
  run "heap_10_eta${eta}" --dim 2 --yield-stress 10 --plastic-viscosity "$eta" --particle-size 2 --config examples/flow-strict-stop.toml
done
printf '[case.stop]\nspeed_m_s = 0.000000001\nhold_s = 9.9\nmax_time_s = 10.0\n' > "$OUT/no-stop-10s.toml"
run heap_10_eta3_10s --dim 2 --yield-stress 10 --plastic-viscosity 3 --particle-size 2 --config "$OUT/no-stop-10s.toml"
# Runs past the stop (docs/validation.md §7a long-run table and §7c heap table, 2026-12-14).
printf '[case.stop]\nspeed_m_s = 0.000000001\nhold_s = 3.9\nmax_time_s = 4.0\n' > "$OUT/no-stop-4s.toml"
for ty in 5 10 15; do
  run "long_${ty}_3" --yield-stress "$ty" --plastic-viscosity 1 --particle-size 3 --config "$OUT/no-stop-4s.toml"
done
printf '[case.stop]\nspeed_m_s = 0.000000001\nhold_s = 5.9\nmax_time_s = 6.0\n' > "$OUT/no-stop-6s.toml"
# The same at the paper's 2 mm (docs/validation.md §7a, 2026-12-14): 40-60 min each on one
# core; tau_y = 5 Pa runs to 6 s (its 4 s value is read from flow_series.csv).
run long_5_2 --yield-stress 5 --plastic-viscosity 1 --particle-size 2 --config "$OUT/no-stop-6s.toml"
for ty in 10 15; do
  run "long_${ty}_2" --yield-stress "$ty" --plastic-viscosity 1 --particle-size 2 --config examples/flow-run-on-4s.toml
done
for eta in 1 3; do
  run "heap_10_eta${eta}_10s" --dim 2 --yield-stress 10 --plastic-viscosity "$eta" --particle-size 2 --config "$OUT/no-stop-10s.toml"
done
run heap_3_10s --dim 2 --yield-stress 3 --plastic-viscosity 1 --particle-size 2 --plate-radius 500 --config "$OUT/no-stop-10s.toml"
run heap_3_6s_1mm --dim 2 --yield-stress 3 --plastic-viscosity 1 --particle-size 1 --plate-radius 500 --config "$OUT/no-stop-6s.toml"
