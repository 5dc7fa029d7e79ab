#!/usr/bin/env python3
"""What a local value margin would cost: margins of three shapes fitted to a raw zone's misses.

    python3 scripts/margin_levers.py ZONE.h5 TRIALS.csv COUNTEREXAMPLES.csv [COARSE.h5]

ZONE.h5 is a zone computed with `value_margin = 0` (its `value` dataset raised back by the
file's margin otherwise), TRIALS.csv from `hjzones verify --csv`, COUNTEREXAMPLES.csv from
`hjzones falsify --counterexamples`; the misses are their false negatives and counterexamples
that stay inside the box. For each shape m(z) >= 0 the smallest margin of that form that covers
every miss (m >= the miss's raw value) is found, and the zone {V <= m} measured as a fraction of
the grid's nodes and of the start slice (as `hjzones volume`): uniform m = a; m = a + b c with c
the clearance max(distance - r_col, 0) of the two vehicles (r_col: the scenario's collision
radius, 2.5 m unless given as HJZONES_R_COL); m = a + b e with e = |V - I V_coarse| the
difference to the same zone solved on the coarser grid COARSE.h5 (same bounds), interpolated
multilinearly. A lower bound of what `hjzones calibrate` finds: it searches again after raising
the margin. Also prints the misses by collision time. Needs h5py and numpy (Debian: python3-h5py).
"""
import csv
import os
import sys

import h5py
import numpy as np

from start_slice_by_speed import read_grid_and_margins, start_slice


def load(path):
    with h5py.File(path, "r") as f:
        names, axes, margin, _ = read_grid_and_margins(f)
        return names, axes, f["value"][...].astype(np.float64) + margin, margin


def nodes(axes, k):
    lower, upper, points, periodic = (x[k] for x in axes)
    return np.linspace(lower, upper, points, endpoint=not periodic)


def linear_along(values, k, axes, x):
    """values on the grid `axes` interpolated along axis k at coordinates x (an array)."""
    lower, upper, n, periodic = (a[k] for a in axes)
    if periodic:
        t = (x - lower) / ((upper - lower) / n)
        i = np.floor(t).astype(int)
        w, i0, i1 = t - i, i % n, (i + 1) % n
    else:
        t = np.clip((x - lower) / ((upper - lower) / (n - 1)), 0, n - 1)
        i0 = np.minimum(np.floor(t).astype(int), n - 2)
        w, i1 = t - i0, i0 + 1
    shape = [1] * values.ndim
    shape[k] = -1
    w = np.reshape(w, shape)
    return np.take(values, i0, axis=k) * (1 - w) + np.take(values, i1, axis=k) * w


def at_state(values, axes, state):
    """values interpolated multilinearly at one state: the 2^N nodes around it are cut out first,
    so a state costs no pass over the grid."""
    cell, weights = [], []
    for k, x in enumerate(state):
        lower, upper, n, periodic = (a[k] for a in axes)
        if periodic:
            t = (x - lower) / ((upper - lower) / n)
            i = int(np.floor(t))
            cell.append([i % n, (i + 1) % n])
        else:
            t = min(max((x - lower) / ((upper - lower) / (n - 1)), 0), n - 1)
            i = min(int(np.floor(t)), n - 2)
            cell.append([i, i + 1])
        weights.append(t - i)
    corners = values[np.ix_(*cell)]
    for w in weights:  # each step removes the leading axis
        corners = corners[0] * (1 - w) + corners[1] * w
    return float(corners)


def distance(names, get):
    if "y_C" in names:  # lane frame: x_R, y_E, y_C
        return np.hypot(get("x_R"), get("y_C") - get("y_E"))
    return np.hypot(get("x_R"), get("y_R"))


def main(zone_path, trials_path, counterexamples_path, coarse_path=None):
    r_col = float(os.environ.get("HJZONES_R_COL", "2.5"))
    names, axes, V, margin = load(zone_path)
    misses = []  # (raw value, state, collision time)
    for row in csv.DictReader(open(trials_path)):
        if row["class"] == "FN" and not row["leaving_axis"]:
            misses.append((float(row["zone_value"]) + margin, row, float(row["closest_time"])))
    for row in csv.DictReader(open(counterexamples_path)):
        if row["leaves_box"] in ("0", "false"):
            misses.append((float(row["zone_value"]) + margin, row, float(row["hit_time"])))
    value = np.array([m[0] for m in misses])
    state = [[float(m[1][n]) for n in names] for m in misses]
    time = np.array([m[2] for m in misses])

    def mesh(n):
        k = names.index(n)
        return nodes(axes, k).reshape([-1 if j == k else 1 for j in range(len(names))])

    clearance = np.maximum(distance(names, mesh) - r_col, 0) * np.ones_like(V)
    miss_clearance = np.array([max(distance(names, lambda n: s[names.index(n)]) - r_col, 0)
                               for s in state])
    fixed = [n for n in ("psi_E", "y_E") if n in names]

    def fractions(m):
        z = V - m
        on_start, _ = start_slice(z, names, *axes, fixed)
        return 100 * np.mean(z <= 0), 100 * np.mean(on_start <= 0)

    g0, s0 = fractions(0)
    print(f"{zone_path}: {len(misses)} misses, largest raw value {value.max():.2f} m; raw zone "
          f"{g0:.2f} % of the grid, {s0:.2f} % of the start slice")

    def fit(shape_name, field, at_misses, slopes):
        for b in slopes:
            a = max(0.0, float(np.max(value - b * at_misses)))
            g, s = fractions(a + b * field)
            print(f"  {shape_name}: a {a:.2f} m, b {b:.2f}: grid {g:.2f} % (+{g - g0:.2f}), "
                  f"start {s:.2f} % (+{s - s0:.2f})")

    fit("uniform", 0.0, 0.0, [0.0])
    fit("clearance", clearance, miss_clearance, [0.02, 0.05, 0.1, 0.15, 0.2])
    if coarse_path:
        _, coarse_axes, C, _ = load(coarse_path)
        for k in range(len(names)):
            C = linear_along(C, k, coarse_axes, nodes(axes, k))
        e = np.abs(V - C)
        e_misses = np.array([at_state(e, axes, s) for s in state])
        print(f"  indicator: median {np.median(e):.2f} m over the grid, at the misses "
              f"{np.median(e_misses):.2f} m; correlation with the misses' values "
              f"{np.corrcoef(value, e_misses)[0, 1]:.2f}")
        fit("indicator", e, e_misses, [0.25, 0.5, 1.0, 2.0])
    print(f"  correlation of the misses' values with collision time "
          f"{np.corrcoef(value, time)[0, 1]:.2f}, with clearance "
          f"{np.corrcoef(value, miss_clearance)[0, 1]:.2f}")
    edges = [0, 1, 2, 3, 3.5, 3.9, np.inf]
    for lo, hi in zip(edges[:-1], edges[1:]):
        sel = (time >= lo) & (time < hi)
        if sel.any():
            print(f"  collision time [{lo}, {hi}) s: {sel.sum()} misses, largest value "
                  f"{value[sel].max():.2f} m")


if __name__ == "__main__":
    if len(sys.argv) not in (4, 5):
        sys.exit(__doc__)
    main(*sys.argv[1:])
