#!/usr/bin/env python3
"""Compare the runs two emulator design directories have in common (same design index).

Usage: tools/compare-designs.py OLD_DIR NEW_DIR [--points]

For every design point in both `runs.csv` files: the spread (two-line, at the arrest) and
the stop time of OLD and NEW, the relative spread change and the stop-time change; then
the RMS and largest change over all common points. `--points` prints the per-point
table, otherwise only the summary line. Used for docs/emulator.md, "Growing the design"
(the built-in design against the rebuild with today's solver).
"""

import csv
import math
import sys
from pathlib import Path


def runs(directory):
    path = Path(directory) / "runs.csv"
    try:
        with open(path, newline="") as f:
            return {int(r["index"]): r for r in csv.DictReader(f)}
    except (OSError, KeyError, ValueError) as e:
        sys.exit(f"{path}: not a design's runs.csv ({e})")


def main(argv):
    args = [a for a in argv if not a.startswith("--")]
    if len(args) != 2:
        sys.exit(__doc__.strip().splitlines()[2])
    old, new = runs(args[0]), runs(args[1])
    common = sorted(set(old) & set(new))
    if not common:
        sys.exit(f"no design point is in both {args[0]} and {args[1]}")
    spread_pct, stop_s = [], []
    if "--points" in argv:
        print("index,yield_stress_pa,plastic_viscosity_pa_s,spread_old_mm,spread_new_mm,"
              "spread_change_percent,stop_old_s,stop_new_s,stop_change_s,steps_old,steps_new")
    for i in common:
        o, n = old[i], new[i]
        so, sn = float(o["spread_m"]), float(n["spread_m"])
        to, tn = float(o["stop_time_s"]), float(n["stop_time_s"])
        spread_pct.append(100.0 * (sn / so - 1.0))
        stop_s.append(tn - to)
        if "--points" in argv:
            print(f"{i},{float(n['yield_stress_pa']):.4g},{float(n['plastic_viscosity_pa_s']):.4g},"
                  f"{so * 1e3:.1f},{sn * 1e3:.1f},{spread_pct[-1]:+.2f},"
                  f"{to:.4f},{tn:.4f},{stop_s[-1]:+.4f},{o['steps']},{n['steps']}")

    def rms(v):
        return math.sqrt(sum(x * x for x in v) / len(v))

    print(f"{len(common)} common points: spread change RMS {rms(spread_pct):.2f} %, "
          f"largest {max(spread_pct, key=abs):+.2f} %; stop-time change RMS "
          f"{rms(stop_s):.4f} s, largest {max(stop_s, key=abs):+.4f} s")


if __name__ == "__main__":
    main(sys.argv[1:])
