#!/usr/bin/env python3
"""Compare two result directories (or two summary.json files) number by number.

Usage: tools/compare-summaries.py A B [--rel TOL]

Every JSON file under A is compared with the file of the same relative path under B
(summary.json of `reproduce`, `invert`, ...). Keys that measure the machine rather than
the model (wall times, CPU times, throughput, cache hits, directories) are skipped.
Numbers must be equal (default) or within --rel relative tolerance; exit 1 on any
difference, with the JSON path of each. CSV files are compared the same way, cell by cell,
except columns whose header names a wall time.
"""
import json, math, os, sys

SKIP = ("wall_time", "time_split", "cpu_time", "elapsed", "particle_steps_per_s", "cache_dir", "cache_hits",
        "simulations", "cached", "out_dir", "threads", "generated", "path", "dir", "rss")


def skipped(key):
    k = key.lower()
    return any(s in k for s in SKIP)


def cmp(a, b, path, tol, diffs):
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if skipped(k):
                continue
            if k not in a or k not in b:
                diffs.append(f"{path}/{k}: only in {'B' if k not in a else 'A'}")
                continue
            cmp(a[k], b[k], f"{path}/{k}", tol, diffs)
    elif isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            diffs.append(f"{path}: length {len(a)} vs {len(b)}")
        for i, (x, y) in enumerate(zip(a, b)):
            cmp(x, y, f"{path}[{i}]", tol, diffs)
    elif isinstance(a, (int, float)) and isinstance(b, (int, float)) and not isinstance(a, bool):
        if a == b or (isinstance(a, float) and math.isnan(a) and math.isnan(b)):
            return
        if tol > 0 and abs(a - b) <= tol * max(abs(a), abs(b)):
            return
        diffs.append(f"{path}: {a!r} vs {b!r}")
    elif a != b:
        diffs.append(f"{path}: {a!r} vs {b!r}")


def csv_rows(p):
    with open(p) as f:
        return [line.rstrip("\n").split(",") for line in f]


def cmp_csv(pa, pb, rel, tol, diffs):
    ra, rb = csv_rows(pa), csv_rows(pb)
    if len(ra) != len(rb):
        diffs.append(f"{rel}: {len(ra)} vs {len(rb)} lines")
        return
    header = ra[0] if ra else []
    keep = [i for i, h in enumerate(header) if not skipped(h)]
    for n, (x, y) in enumerate(zip(ra, rb)):
        for i in keep:
            u = x[i] if i < len(x) else None
            v = y[i] if i < len(y) else None
            if u == v:
                continue
            try:
                fu, fv = float(u), float(v)
                if tol > 0 and abs(fu - fv) <= tol * max(abs(fu), abs(fv)):
                    continue
            except (TypeError, ValueError):
                pass
            diffs.append(f"{rel}:{n + 1}:{header[i] if i < len(header) else i}: {u} vs {v}")


def files(root):
    if os.path.isfile(root):
        return {"": root}
    out = {}
    for d, _, fs in os.walk(root):
        if os.sep + "cache" in d[len(root):] or "frames" in d[len(root):]:
            continue
        for f in fs:
            if f.endswith((".json", ".csv")):
                p = os.path.join(d, f)
                out[os.path.relpath(p, root)] = p
    return out


def main():
    args = sys.argv[1:]
    tol = 0.0
    if "--rel" in args:
        i = args.index("--rel")
        tol = float(args[i + 1])
        del args[i:i + 2]
    if len(args) != 2:
        print(__doc__)
        return 2
    fa, fb = files(args[0]), files(args[1])
    diffs = []
    for rel in sorted(set(fa) | set(fb)):
        if rel not in fa or rel not in fb:
            diffs.append(f"{rel}: only in {'B' if rel not in fa else 'A'}")
            continue
        if rel.endswith(".json") or rel == "":
            with open(fa[rel]) as f:
                a = json.load(f)
            with open(fb[rel]) as f:
                b = json.load(f)
            cmp(a, b, rel or "summary", tol, diffs)
        else:
            cmp_csv(fa[rel], fb[rel], rel, tol, diffs)
    for d in diffs[:200]:
        print(d)
    print(f"{len(fa)} files compared, {len(diffs)} differences")
    return 1 if diffs else 0


if __name__ == "__main__":
    sys.exit(main())
