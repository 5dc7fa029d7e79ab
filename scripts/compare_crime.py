#!/usr/bin/env python3
"""Compares hjzones zone membership with commonroad-crime's classic criticality measures.

Input: a CommonRoad scenario and the table `hjzones scene ZONE.h5 SCENARIO.xml --out TABLE.csv`
wrote for it (one row per time step and other obstacle, with the ego's pose and the zone class).
The ego of the table becomes commonroad-crime's ego vehicle: the scenario obstacle it is (same
position at every step), or else a new dynamic obstacle that drives the table's ego poses with
commonroad-crime's default vehicle shape (BMW 320i, 4.508 m x 1.61 m). For every row it computes

  ttc   time-to-collision (constant accelerations, along the ego's lane; inf unless the other
        vehicle is ahead of the ego in the same lanelet or its predecessor/successor)
  thw   time headway (ego's recorded future reaching the other's rear; same-lane only)
  hw    distance headway along the ego's reference path (same-lane only)
  wttc  worst-time-to-collision (both vehicles may accelerate with a_max in any direction)
  dce   distance of closest encounter over the recorded futures, ttce its time from now

then writes the joined table, cross-tabulates zone class against TTC (and THW, WTTC) criticality
and prints the most telling disagreements. Runs in the venv of scripts/setup-python.sh.

A measure that raises for a pair is recorded as undefined (empty) and counted. Seen with
commonroad-crime 0.4.5: HW/THW/TTC raise CartesianProjectionDomainError when the other vehicle
lies outside the ego's reference path (they catch only ValueError); WTTC raises IndexError when
the two vehicles' bounding discs already overlap (no positive root). TTC projects both speeds
with the cosine of the lane's absolute orientation, not of the heading relative to the lane, and
takes the other vehicle's speed and acceleration as magnitudes (an oncoming car counts as going
the ego's way, a braking one as speeding up); on lanes not aligned with the x axis its values
differ from distance / closing speed (US101: 1.3-2.5 times).
"""
import argparse
import collections
import contextlib
import csv
import io
import logging
import math
import sys
import time

import numpy as np
from commonroad.common.file_reader import CommonRoadFileReader
from commonroad.geometry.shape import Rectangle
from commonroad.prediction.prediction import TrajectoryPrediction
from commonroad.scenario.obstacle import DynamicObstacle, ObstacleType
from commonroad.scenario.state import CustomState, InitialState
from commonroad.scenario.trajectory import Trajectory
from commonroad_crime.data_structure.configuration import CriMeConfiguration
from commonroad_crime.measure import HW, THW, TTC, TTCE, WTTC

CLASSES = ["zone", "baseline_only", "neither", "off_grid"]
MEASURES = ["ttc", "thw", "hw", "wttc", "dce", "ttce"]
EGO_TOLERANCE = 0.05  # m: the table's ego is a scenario obstacle if it is this close at every step


def read_table(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    for r in rows:
        r["step"], r["object"] = int(r["step"]), int(r["object"])
    ego = {}
    for r in rows:
        ego[r["step"]] = tuple(float(r[k]) for k in ("ego_x", "ego_y", "ego_heading", "ego_speed"))
    steps = sorted(ego)
    if steps != list(range(steps[0], steps[-1] + 1)):
        sys.exit(f"{path}: the table's steps are not contiguous, the ego trajectory has gaps")
    return rows, ego


def ego_obstacle_id(scenario, ego):
    """The id of the scenario obstacle that is at the table's ego pose at every step, or None."""
    for o in scenario.dynamic_obstacles:
        states = [o.state_at_time(k) for k in ego]
        if all(s is not None and math.dist(s.position, ego[k][:2]) < EGO_TOLERANCE
               for k, s in zip(ego, states)):
            return o.obstacle_id
    return None


def add_ego(scenario, ego, config):
    """Adds the table's ego poses as a new dynamic obstacle; returns its id."""
    steps = sorted(ego)

    def state(cls, k):
        x, y, heading, speed = ego[k]
        return cls(time_step=k, position=np.array([x, y]), orientation=heading, velocity=speed,
                   acceleration=0.0, yaw_rate=0.0, slip_angle=0.0)

    shape = Rectangle(config.vehicle.params.l, config.vehicle.params.w)
    trajectory = Trajectory(steps[1], [state(CustomState, k) for k in steps[1:]])
    ego_id = scenario.generate_object_id()
    scenario.add_objects(DynamicObstacle(ego_id, ObstacleType.CAR, shape,
                                         state(InitialState, steps[0]),
                                         TrajectoryPrediction(trajectory, shape)))
    scenario.assign_obstacles_to_lanelets(obstacle_ids={ego_id})
    return ego_id


def evaluate(measures, rows, counts):
    """Adds the measure values to every row; counts inf / undefined values and exceptions."""
    quiet = io.StringIO()  # commonroad-crime prints its warnings to stdout
    for r in sorted(rows, key=lambda r: (r["object"], r["step"])):  # fewer obstacle deep copies
        errors = []
        for name, m in measures.items():
            try:
                with contextlib.redirect_stdout(quiet):
                    if name == "ttce":
                        m._dce_object.value = math.nan  # TTCE keeps its DCE; read both off it
                    v = m.compute(vehicle_id=r["object"], time_step=r["step"], verbose=False)
                    v = math.nan if v is None else float(v)
                    if name == "ttce":
                        d = m._dce_object.value
                        r["dce"] = math.nan if d is None else float(d)
            except Exception as e:  # noqa: BLE001 -- a measure failing for a pair is data here
                v = math.nan
                errors.append(f"{name}:{type(e).__name__}")
                counts[name, "exception " + type(e).__name__] += 1
                if name == "ttce":
                    r["dce"] = math.nan
            r[name] = v
        for name in MEASURES:
            v = r[name]
            counts[name, "inf" if v == math.inf else "nan" if math.isnan(v) else "finite"] += 1
        r["errors"] = ";".join(errors)
        # the other obstacle in the ego's frame (ahead/left positive), for reading the examples
        ex, ey, eh, _ = (float(r[k]) for k in ("ego_x", "ego_y", "ego_heading", "ego_speed"))
        dx, dy = float(r["x"]) - ex, float(r["y"]) - ey
        r["ahead"] = math.cos(eh) * dx + math.sin(eh) * dy
        r["left"] = -math.sin(eh) * dx + math.cos(eh) * dy
        r["dist"] = math.hypot(dx, dy)


def criticality(v, threshold):
    if math.isnan(v) or v < 0:
        return "undefined"
    return "critical" if v < threshold else "inf" if v == math.inf else "not critical"


def crosstab(rows, measure, threshold):
    cols = ["critical", "not critical", "inf", "undefined"]
    n = collections.Counter((r["class"], criticality(r[measure], threshold)) for r in rows)
    head = f"| class | {measure} < {threshold:g} s | >= {threshold:g} s | inf | undefined | total |"
    lines = [head, "|" + " --- |" * 6]
    for c in CLASSES:
        cells = [n[c, k] for k in cols]
        lines.append(f"| {c} | " + " | ".join(map(str, cells)) + f" | {sum(cells)} |")
    cells = [sum(n[c, k] for c in CLASSES) for k in cols]
    lines.append("| total | " + " | ".join(map(str, cells)) + f" | {sum(cells)} |")
    return "\n".join(lines)


def fmt(v, digits=2):
    if isinstance(v, float):
        return "" if math.isnan(v) else "inf" if v == math.inf else f"{v:.{digits}f}"
    return str(v)


def examples(rows, keep, order, count):
    """Up to `count` rows that pass `keep`, best by `order`: one per object first, then one per
    object and second."""
    ranked = sorted(filter(keep, rows), key=order)
    picked, seen = [], set()
    for key in (lambda r: r["object"], lambda r: (r["object"], r["step"] // 10)):
        for r in ranked:
            if len(picked) < count and key(r) not in seen and r not in picked:
                picked.append(r)
                seen.add(key(r))
    picked.sort(key=order)
    cols = ["step", "object", "class", "value", "ttc", "thw", "hw", "wttc", "dce", "ttce",
            "ahead", "left", "dist", "speed", "ego_speed"]
    lines = ["| " + " | ".join(cols) + " |", "|" + " --- |" * len(cols)]
    for r in picked:
        lines.append("| " + " | ".join(fmt(r[c]) if c in r else "" for c in cols) + " |")
    return "\n".join(lines) if picked else "(none)"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("scenario", help="CommonRoad scenario XML")
    ap.add_argument("table", help="the hjzones scene table of that scenario (CSV)")
    ap.add_argument("--out", required=True, help="joined CSV to write")
    ap.add_argument("--ttc-threshold", type=float, default=3.0,
                    help="TTC (and WTTC) below this many seconds counts as critical; default 3.0: "
                         "a common cut-off in traffic-conflict studies (1.5-4 s are in use), "
                         "above commonroad-crime's own 2 s default for TET/TIT, so it errs "
                         "towards flagging")
    ap.add_argument("--thw-threshold", type=float, default=1.0,
                    help="time headway below this many seconds counts as critical; default 1.0 "
                         "(a common tailgating cut-off; German law fines below 0.9 s)")
    ap.add_argument("--examples", type=int, default=3, help="examples per list (default 3)")
    args = ap.parse_args()
    logging.getLogger("commonroad_crime").setLevel(logging.ERROR)
    logging.getLogger().setLevel(logging.ERROR)

    t0 = time.time()
    scenario, _ = CommonRoadFileReader(args.scenario).open(lanelet_assignment=True)
    rows, ego = read_table(args.table)
    config = CriMeConfiguration()
    ego_id = ego_obstacle_id(scenario, ego)
    what = f"scenario obstacle {ego_id}"
    if ego_id is None:
        ego_id = add_ego(scenario, ego, config)
        what = f"added obstacle {ego_id} (table's ego poses, {config.vehicle.params.l} m x " \
               f"{config.vehicle.params.w} m)"
    config.update(ego_id=ego_id, sce=scenario)
    with contextlib.redirect_stdout(io.StringIO()):
        measures = {"ttc": TTC(config), "thw": THW(config), "hw": HW(config),
                    "wttc": WTTC(config), "ttce": TTCE(config)}
    counts = collections.Counter()
    evaluate(measures, rows, counts)

    fields = ["step", "time", "object", "type", "class", "value", "baseline_value",
              "ahead", "left", "dist"] + MEASURES + ["errors"]
    with open(args.out, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=fields, extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow({k: fmt(r[k], 4) for k in fields})

    thr, steps = args.ttc_threshold, sorted(ego)
    print(f"# {scenario.scenario_id}: {len(rows)} rows, steps {steps[0]}-{steps[-1]}, "
          f"{len({r['object'] for r in rows})} objects; ego = {what}")
    print(f"\n## zone class x TTC (threshold {thr:g} s)\n\n{crosstab(rows, 'ttc', thr)}")
    print(f"\n## zone class x THW (threshold {args.thw_threshold:g} s)\n\n"
          f"{crosstab(rows, 'thw', args.thw_threshold)}")
    print(f"\n## zone class x WTTC (threshold {thr:g} s)\n\n{crosstab(rows, 'wttc', thr)}")
    print("\n## values per measure\n")
    for m in MEASURES:
        print(f"- {m}: " + ", ".join(f"{k} {n}" for (mm, k), n in sorted(counts.items()) if mm == m))
    print(f"\n## zone flags it (class zone), TTC calls it harmless (>= {thr:g} s or inf); "
          "closest to the ego first, pairs already in contact (dce = ttce = 0) left out\n")
    print(examples(rows, lambda r: r["class"] == "zone" and r["ttc"] >= thr
                   and not (r["dce"] == 0 and r["ttce"] == 0), lambda r: r["dist"], args.examples))
    print(f"\n## TTC calls it critical (< {thr:g} s), the zone leaves it out (neither / "
          "baseline_only); smallest TTC first\n")
    print(examples(rows, lambda r: r["class"] in ("neither", "baseline_only")
                   and criticality(r["ttc"], thr) == "critical",
                   lambda r: r["ttc"], args.examples))
    print("\n## TTC critical, off the zone's grid\n")
    print(examples(rows, lambda r: r["class"] == "off_grid"
                   and criticality(r["ttc"], thr) == "critical",
                   lambda r: r["ttc"], args.examples))
    print(f"\nwrote {args.out}; {time.time() - t0:.1f} s after the imports")


if __name__ == "__main__":
    main()
