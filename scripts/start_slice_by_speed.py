#!/usr/bin/env python3
"""Where a maneuver removes volume: the start slice's zone and baseline fractions per ego speed.

    python3 scripts/start_slice_by_speed.py ZONE.h5 [ZONE.h5 ...]

For each zone file (with a `baseline` dataset) and each node of its `v_E` axis: the fraction of
the start slice's nodes inside the zone and inside the baseline, as stored (both lowered by the
file's value margins) and without them (V + margin <= 0), and their ratios. The start slice is the
maneuver's start (psi_E = 0; and y_E = 0 for the lane-frame maneuvers), V interpolated linearly
across those axes from the nodes around 0, as `hjzones volume` does; summed over the speeds it
is that command's start ratio. Needs h5py and numpy (Debian: python3-h5py).
"""
import sys

import h5py
import numpy as np


def attribute_text(attrs, name):
    v = attrs[name]
    return v.decode() if isinstance(v, bytes) else str(v)


def read_grid_and_margins(f):
    """An open zone file's axis names, [lower, upper, points, periodic] lists and value margins
    (zone, baseline): 0 without the attribute, the zone's for a file without the baseline's own."""
    a = f.attrs
    names = [n.decode() if isinstance(n, bytes) else str(n) for n in a["axis_names"]]
    axes = [list(a[k]) for k in ("lower", "upper", "points", "periodic")]
    margin = float(attribute_text(a, "value_margin")) if "value_margin" in a else 0.0
    base_margin = (float(attribute_text(a, "baseline_value_margin"))
                   if "baseline_value_margin" in a else margin)
    return names, axes, margin, base_margin


def at_zero(values, axis, lower, spacing):
    """values interpolated linearly along `axis` at coordinate 0."""
    t = (0.0 - lower) / spacing
    i = min(int(np.floor(t)), values.shape[axis] - 2)
    w = t - i
    a = np.take(values, i, axis=axis)
    b = np.take(values, i + 1, axis=axis)
    return (1 - w) * a + w * b


def start_slice(values, names, lower, upper, points, periodic, fixed):
    # Highest axis first, so that the lower axes' positions stay valid.
    for name in sorted(fixed, key=names.index, reverse=True):
        k = names.index(name)
        spacing = (upper[k] - lower[k]) / (points[k] if periodic[k] else points[k] - 1)
        values = at_zero(values, k, lower[k], spacing)
        names = names[:k] + names[k + 1:]
    return values, names


def main(paths):
    for path in paths:
        with h5py.File(path, "r") as f:
            names, axes, margin, base_margin = read_grid_and_margins(f)
            lower, upper, points, periodic = axes
            fixed = [n for n in ("psi_E", "y_E") if n in names]
            zone = f["value"][...].astype(np.float64)
            base = f["baseline"][...].astype(np.float64)
        z, rest = start_slice(zone, names, lower, upper, points, periodic, fixed)
        b, _ = start_slice(base, names, lower, upper, points, periodic, fixed)
        k = rest.index("v_E")
        kv = names.index("v_E")
        speeds = np.linspace(lower[kv], upper[kv], points[kv])
        print(f"{path}: start slice ({', '.join(n + ' = 0' for n in fixed)}), value margins "
              f"{margin:.2f} m (zone), {base_margin:.2f} m (baseline)")
        print(f"  {'v_E':>6} {'zone':>8} {'baseline':>9} {'ratio':>7}   {'raw zone':>8} "
              f"{'raw base':>8} {'raw ratio':>9}")
        for i, v in enumerate(speeds):
            zi, bi = np.take(z, i, axis=k), np.take(b, i, axis=k)
            fz, fb = np.mean(zi <= 0), np.mean(bi <= 0)
            rz, rb = np.mean(zi + margin <= 0), np.mean(bi + base_margin <= 0)
            ratio = lambda x, y: f"{100 * x / y:.1f}%" if y > 0 else "-"
            print(f"  {v:>6.2f} {100 * fz:>7.2f}% {100 * fb:>8.2f}% {ratio(fz, fb):>7}   "
                  f"{100 * rz:>7.2f}% {100 * rb:>7.2f}% {ratio(rz, rb):>9}")
        fz, fb = np.mean(z <= 0), np.mean(b <= 0)
        rz, rb = np.mean(z + margin <= 0), np.mean(b + base_margin <= 0)
        print(f"  {'all':>6} {100 * fz:>7.2f}% {100 * fb:>8.2f}% {100 * fz / fb:>6.1f}%   "
              f"{100 * rz:>7.2f}% {100 * rb:>7.2f}% {100 * rz / rb:>8.1f}%")


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    main(sys.argv[1:])
