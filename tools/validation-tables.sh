#!/usr/bin/env bash
# Regenerate the numbers in docs/validation.md. Usage: tools/validation-tables.sh [OUTDIR]
# Each run writes OUTDIR/<name>/summary.json; a one-line digest per run goes to stdout.
set -uo pipefail
out=${1:-out/validation}
bin=${BIN:-target/release/slurry-mps}
mkdir -p "$out"
digest() { python3 -c "import json,sys; d=json.load(open(sys.argv[1])); print(sys.argv[2], {k: d[k] for k in sys.argv[3:] if k in d})" "$@"; }
for l0 in 0.005 0.0025 0.00125; do
  $bin validate dambreak --spacing $l0 --out "$out/dambreak_$l0" --quiet > /dev/null
  digest "$out/dambreak_$l0/summary.json" "dambreak l0=$l0" max_front_error_percent particles steps wall_time_s
done
for r in 100 1000 10000; do
  for l0 in 0.001 0.0005 0.00025; do
    $bin validate poiseuille --viscosity-ratio $r --spacing $l0 --out "$out/poiseuille_${r}_$l0" --quiet > /dev/null
    digest "$out/poiseuille_${r}_$l0/summary.json" "poiseuille R=$r l0=$l0" l2_error_percent l2_error_vs_ideal_bingham_percent steps dt_mean_s viscous_iterations_mean
  done
done
# The same channel with the lattice-constant viscous Laplacian (docs/validation.md §4, last column).
printf '[solver.viscous]\nmoment_corrected = false\n' > "$out/lattice-constant.toml"
for r in 100 1000 10000; do
  for l0 in 0.001 0.0005 0.00025; do
    $bin validate poiseuille --viscosity-ratio $r --spacing $l0 --config "$out/lattice-constant.toml" --out "$out/poiseuille-lc_${r}_$l0" --quiet > /dev/null
    digest "$out/poiseuille-lc_${r}_$l0/summary.json" "poiseuille lattice-constant R=$r l0=$l0" l2_error_percent
  done
done
# Bingham film a few particles thick (docs/validation.md §4a): wall law vs particle viscosity.
printf '[case]\nyield_stress = 5.0\n' > "$out/film.toml"
printf '[case]\nyield_stress = 5.0\n[solver.viscous]\nmoment_corrected = false\n' > "$out/film-lc.toml"
printf '[case]\nyield_stress = 5.0\n[solver.viscous]\nwall_viscosity = "particle"\nmoment_corrected = false\n' > "$out/film-particle.toml"
for c in film film-lc film-particle; do
  for l0 in 0.001 0.0005 0.00025; do
    $bin validate poiseuille --film --half-width 5 --viscosity-ratio 1000 --spacing $l0 --config "$out/$c.toml" --out "$out/${c}_$l0" --quiet > /dev/null
    digest "$out/${c}_$l0/summary.json" "$c l0=$l0" l2_error_percent steps
  done
done
# Very viscous column at rest (docs/validation.md §2): incremental projection on and off.
printf '[case]\nviscosity = 200.0\n' > "$out/viscous-column.toml"
printf '[case]\nviscosity = 200.0\n[solver.viscous]\nincremental_pressure = false\n' > "$out/viscous-column-classic.toml"
for c in viscous-column viscous-column-classic; do
  $bin validate hydrostatic --dim 2 --spacing 0.01 --config "$out/$c.toml" --out "$out/$c" --quiet > /dev/null
  digest "$out/$c/summary.json" "$c" pressure_error_percent wall_pressure_error_percent
done
for l0 in 0.02 0.01 0.005; do
  $bin validate hydrostatic --dim 2 --spacing $l0 --out "$out/hydro2d_$l0" --quiet > /dev/null
  digest "$out/hydro2d_$l0/summary.json" "hydrostatic 2D l0=$l0" pressure_error_percent wall_pressure_error_percent kinetic_energy_max_j kinetic_energy_final_j final_max_speed_m_s steps
done
for l0 in 0.04 0.02 0.01; do
  $bin validate hydrostatic --dim 3 --spacing $l0 --out "$out/hydro3d_$l0" --quiet > /dev/null
  digest "$out/hydro3d_$l0/summary.json" "hydrostatic 3D l0=$l0" pressure_error_percent wall_pressure_error_percent kinetic_energy_max_j kinetic_energy_final_j final_max_speed_m_s steps particles
done
for l0 in 0.01; do
  $bin validate dambreak --dim 3 --spacing $l0 --out "$out/dambreak3d_$l0" --quiet > /dev/null
  digest "$out/dambreak3d_$l0/summary.json" "dambreak 3D l0=$l0" max_front_error_percent particles steps wall_time_s
done
