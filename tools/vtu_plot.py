#!/usr/bin/env python3
"""Developer helper: scatter-plot slurry-mps VTU frames (raw appended binary) to PNG.

usage: vtu_plot.py FRAME.vtu [FRAME.vtu ...] --out plot.png [--field pressure]
Needs numpy and matplotlib (not required by the project itself).
"""
import re, sys, struct
import numpy as np

def read_vtu(path):
    data = open(path, 'rb').read()
    head_end = data.index(b'<AppendedData')
    head = data[:head_end].decode()
    start = data.index(b'_', head_end) + 1
    arrays = {}
    for m in re.finditer(r'<DataArray([^>]*)>', head):
        attrs = dict(re.findall(r'(\w+)="([^"]*)"', m.group(1)))
        if 'offset' not in attrs:
            continue
        off = start + int(attrs['offset'])
        nbytes = struct.unpack('<Q', data[off:off + 8])[0]
        dt = {'Float64': '<f8', 'UInt8': 'u1', 'UInt32': '<u4', 'Int64': '<i8'}[attrs['type']]
        a = np.frombuffer(data[off + 8: off + 8 + nbytes], dtype=dt)
        nc = int(attrs.get('NumberOfComponents', 1))
        arrays[attrs.get('Name', 'points')] = a.reshape(-1, nc) if nc > 1 else a
    return arrays

def main():
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    args = sys.argv[1:]
    out = args[args.index('--out') + 1]
    field = args[args.index('--field') + 1] if '--field' in args else 'pressure'
    frames = [a for a in args if a.endswith('.vtu')]
    fig, axes = plt.subplots(len(frames), 1, figsize=(10, 3.2 * len(frames)), squeeze=False)
    for ax, f in zip(axes[:, 0], frames):
        a = read_vtu(f)
        pts = a['Points']
        k = a['kind']
        val = a[field] if a[field].ndim == 1 else np.linalg.norm(a[field], axis=1)
        sc = ax.scatter(pts[:, 0], pts[:, 1], c=np.where(k == 0, val, np.nan), s=2, cmap='viridis')
        ax.scatter(pts[k > 0, 0], pts[k > 0, 1], c='grey', s=1)
        fs = a['free_surface'] > 0
        ax.scatter(pts[fs & (k == 0), 0], pts[fs & (k == 0), 1], c='red', s=1)
        ax.set_aspect('equal'); ax.set_title(f)
        fig.colorbar(sc, ax=ax)
    fig.tight_layout(); fig.savefig(out, dpi=90)

if __name__ == '__main__':
    main()
