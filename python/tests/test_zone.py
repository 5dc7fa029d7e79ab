"""The Python API against the C++ one: a tiny turn zone computed from Python, its values at
random states against `hjzones query` (the C++ Zone behind the command line), the grid as a
numpy view equal to the values at the nodes, the off-grid answer, world poses to joint
coordinates, bad input refused with a message, and the scene, frames and filter functions
against `hjzones scene`, `hjzones frames` and `hjzones filter`."""
import csv
import json
import math
import os
import subprocess

import numpy as np
import pytest

import hjzones

DATA = os.path.join(os.path.dirname(__file__), "..", "..", "tests", "data")
with open(os.path.join(DATA, "tiny_turn.toml")) as f:
    TINY = f.read()  # the tests' tiny turn zone, 1 s horizon


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    d = tmp_path_factory.mktemp("zone")
    (d / "tiny.toml").write_text(TINY)
    calls = []
    with pytest.warns(RuntimeWarning, match="the zone touches the grid boundary at psi_E upper"):
        zone = hjzones.compute(str(d / "tiny.toml"), str(d / "tiny.h5"), baseline=True,
                               threads=1,
                               progress=lambda phase, t, horizon: calls.append((phase, t, horizon)))
    return zone, d, calls


def random_states(zone, n, seed):
    rng = np.random.default_rng(seed)
    cols = []
    for k in range(zone.rank):
        c = zone.coordinates(k)
        step = c[1] - c[0]
        upper = c[-1] + (step if k == 3 else 0)  # psi_C is periodic: its period's end
        cols.append(rng.uniform(c[0], upper, n))
    return np.column_stack(cols)


def test_compute_reports_progress_and_opens_the_file(tiny):
    zone, _, calls = tiny
    phases = {p for p, _, _ in calls}
    assert {"ego", "zone", "baseline"} <= phases
    assert all(0 <= t <= h + 1e-9 for _, t, h in calls)
    assert zone.rank == 6 and zone.has_baseline and zone.maneuver == "turn"
    assert zone.axis_names == ["x_R", "y_R", "psi_E", "psi_C", "v_E", "v_C"]


def test_values_equal_the_command_lines(tiny):
    zone, d, _ = tiny
    states = random_states(zone, 200, 1)
    with open(d / "states.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(zone.axis_names)
        w.writerows(states.tolist())
    out = subprocess.run([os.environ["HJZONES_CLI"], "query", str(d / "tiny.h5"),
                          str(d / "states.csv"), "--dataset", "both"],
                         check=True, capture_output=True, text=True).stdout.splitlines()
    rows = list(csv.DictReader(out))
    assert len(rows) == 200
    v = zone.value(states)
    b = zone.value(states, dataset="baseline")
    verdict = zone.verdict(states)
    assert v.shape == (200,) and v.dtype == np.float64
    for i, r in enumerate(rows):
        assert float(r["value"]) == pytest.approx(v[i], rel=1e-8, abs=1e-8)
        assert float(r["baseline_value"]) == pytest.approx(b[i], rel=1e-8, abs=1e-8)
        assert r["verdict"] == hjzones.Verdict(verdict[i]).name.lower()
    # One state at a time: the batch's numbers.
    assert zone.value(states[7]) == v[7]
    assert zone.verdict(states[7]) == hjzones.Verdict(verdict[7])


def test_grid_is_a_read_only_view_holding_the_node_values(tiny):
    zone, _, _ = tiny
    g = zone.grid()
    assert g.shape == (9, 9, 6, 6, 3, 3) and g.dtype == np.float32
    assert not g.flags.writeable and not g.flags.owndata
    assert np.shares_memory(g, zone.grid())
    idx = (2, 5, 1, 4, 0, 2)
    node = [zone.coordinates(k)[i] for k, i in enumerate(idx)]
    assert zone.value(np.array(node)) == pytest.approx(float(g[idx]), abs=1e-6)
    with pytest.raises(ValueError):
        g[idx] = 0


def test_off_the_grid_and_periodic_wrap(tiny):
    zone, _, _ = tiny
    s = random_states(zone, 1, 2)[0]
    far = s.copy()
    far[0] = 1e4
    assert math.isnan(zone.value(far))
    assert zone.verdict(far) == hjzones.Verdict.OFF_GRID
    wrapped = s.copy()
    wrapped[3] += 2 * math.pi
    assert zone.value(wrapped) == pytest.approx(zone.value(s), abs=1e-9)


def test_joint_state_of_world_poses(tiny):
    zone, _, _ = tiny
    # The ego at the rail's start heading along it, an object 10 m ahead: x_R = 10, y_R = 0 in
    # the start's frame, psi_E = 0, the object's heading relative to the start's.
    ego = hjzones.Pose(5.0, 7.0, 0.3, 8.0)
    obj = hjzones.Pose(5.0 + 10 * math.cos(0.3), 7.0 + 10 * math.sin(0.3), 0.8, 6.0)
    z = zone.joint_state(ego, obj, hjzones.Frame(5.0, 7.0, 0.3))
    assert z == pytest.approx([10, 0, 0, 0.5, 8, 6], abs=1e-9)


def test_bad_input_is_refused_with_a_message(tiny, tmp_path):
    zone, _, _ = tiny
    with pytest.raises(ValueError, match=r"shape \(n, 6\)"):
        zone.value(np.zeros((3, 5)))
    bad = tmp_path / "noise.h5"
    bad.write_bytes(bytes(range(256)) * 16)
    with pytest.raises(RuntimeError, match="noise.h5"):
        hjzones.Zone(str(bad))
    with pytest.raises(ValueError, match="dataset"):
        zone.value(np.zeros(6), dataset="both")


def test_an_exception_in_progress_stops_compute_and_writes_nothing(tmp_path):
    (tmp_path / "tiny.toml").write_text(TINY)

    def stop(phase, t, horizon):
        if phase == "zone":
            raise ValueError("stop here")

    with pytest.raises(ValueError, match="stop here"):
        hjzones.compute(str(tmp_path / "tiny.toml"), str(tmp_path / "x.h5"), progress=stop)
    assert not (tmp_path / "x.h5").exists()
    with pytest.raises(ValueError, match="tiny.toml"):
        (tmp_path / "tiny.toml").write_text(TINY.replace("horizon = 1.0", "horizon = -1.0"))
        hjzones.compute(str(tmp_path / "tiny.toml"), str(tmp_path / "x.h5"))


def test_compute_is_the_command_lines_job(tiny, tmp_path):
    """compute runs `hjzones compute`'s job: its report lines, its warnings, and a checkpoint left
    by an interrupted run from which resume=True finishes the fixture's file bit for bit."""
    zone, _, _ = tiny
    (tmp_path / "tiny.toml").write_text(TINY)
    out = str(tmp_path / "r.h5")

    def stop(phase, t, horizon):
        if phase == "baseline" and t > 0:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        hjzones.compute(str(tmp_path / "tiny.toml"), out, threads=1, progress=stop)
    assert not os.path.exists(out) and os.path.exists(out + ".checkpoint")
    lines = []
    with pytest.warns(RuntimeWarning, match="the zone touches the grid boundary at psi_E upper"):
        resumed = hjzones.compute(str(tmp_path / "tiny.toml"), out, threads=1, resume=True,
                                  log=lines.append)
    assert lines[0].startswith("resuming from " + out + ".checkpoint (phase ")
    assert "plan: ego" in lines[2] and lines[-1] == "  wrote " + out
    assert not os.path.exists(out + ".checkpoint")
    for dataset in ("zone", "baseline"):
        assert np.array_equal(resumed.grid(dataset), zone.grid(dataset))
    # A checkpoint of other options is refused, naming the attribute that differs.
    with pytest.raises(KeyboardInterrupt):
        hjzones.compute(str(tmp_path / "tiny.toml"), out, threads=1, progress=stop)
    with pytest.raises(RuntimeError, match="checkpoint"):
        hjzones.compute(str(tmp_path / "tiny.toml"), out, threads=1, resume=True,
                        accuracy="high")
    with pytest.raises(ValueError, match="ComputeJob.checkpoint_every"):
        hjzones.compute(str(tmp_path / "tiny.toml"), out, checkpoint_every=-1.0)
    with pytest.raises(ValueError, match="ComputeJob.memory_per_rank_mib"):
        hjzones.compute(str(tmp_path / "tiny.toml"), out, memory_per_rank_mib=-1.0)
    with pytest.raises(ValueError, match="more than the limit of 1.0 MiB"):
        hjzones.compute(str(tmp_path / "tiny.toml"), out, memory_per_rank_mib=1.0)


def test_verify_falsify_tightness_calibrate_are_the_command_lines_jobs(tmp_path):
    """verify, falsify, tightness and calibrate on a coarse 4 s turn (the tiny one's 1 s are too
    short for the turn to complete), against `hjzones verify`, `falsify` and `tightness` on the
    same file, seed and options: the same counts; verify resumed from its CSV gives them again; the calibrated
    file holds the margin it reports, uniform or local; bad input is refused before any trial."""
    coarse = (TINY.replace("horizon = 1.0", "horizon = 4.0").replace("points = 9", "points = 5")
              .replace("points = 6", "points = 4"))
    (tmp_path / "c.toml").write_text(coarse)
    zone_path = str(tmp_path / "c.h5")
    with pytest.warns(RuntimeWarning):
        hjzones.compute(str(tmp_path / "c.toml"), zone_path, threads=1)
    cli = os.environ["HJZONES_CLI"]
    lines, done = [], []
    v = hjzones.verify(zone_path, trials=96, csv=str(tmp_path / "t.csv"), threads=1,
                       progress=lambda d, n: done.append((d, n)), log=lines.append)
    assert v["trials"] == 96
    assert (v["true_positives"] + v["true_negatives"] + v["false_positives"]
            + v["false_negatives"]) == 96
    assert lines[-1] == "wrote " + str(tmp_path / "t.csv") + " (96 trials)"
    assert done and all(0 <= d <= n == 96 for d, n in done)
    table = subprocess.run([cli, "verify", zone_path, "--trials", "96", "--quiet"], check=True,
                           capture_output=True, text=True).stdout
    assert v["report"].split("\n", 1)[1] in table  # the first line holds the time taken
    again = hjzones.verify(zone_path, trials=96, csv=str(tmp_path / "t.csv"), resume=True)
    assert {k: again[k] for k in v if k != "report"} == {k: v[k] for k in v if k != "report"}
    f = hjzones.falsify(zone_path, states=6, threads=1,
                        counterexamples=str(tmp_path / "ce.csv"))
    assert f["states"] == 6 and os.path.exists(tmp_path / "ce.csv")
    searched = subprocess.run([cli, "falsify", zone_path, "--states", "6", "--quiet"],
                              check=True, capture_output=True, text=True).stdout
    assert f["report"].split("\n", 1)[1] in searched
    t = hjzones.tightness(zone_path, states=6, threads=1, csv=str(tmp_path / "inside.csv"))
    assert t["states"] == 6 and 0 <= t["witnessed"] + t["leaving"] <= 6
    assert 0 <= t["witnessed_lower_bound"] <= t["witnessed"] / 6
    inside = subprocess.run([cli, "tightness", zone_path, "--states", "6", "--quiet"],
                            check=True, capture_output=True, text=True).stdout
    assert t["report"].split("\n", 1)[1] in inside
    out = str(tmp_path / "cal.h5")
    c = hjzones.calibrate(zone_path, out, trials=96, states=6, confirm_states=6, threads=1)
    assert c["written"] and c["rounds"] >= 1
    assert hjzones.Zone(out).value_margin == pytest.approx(c["margin"], abs=1e-12)
    assert hjzones.Zone(out).value_margin_per_clearance == c["margin_per_clearance"] == 0
    assert not os.path.exists(out + ".rounds.csv")
    local = str(tmp_path / "local.h5")  # a local margin: its growth held, its uniform part found
    c = hjzones.calibrate(zone_path, local, trials=96, states=6, confirm_states=6, threads=1,
                          per_clearance=0.02)
    assert c["written"] and c["margin_per_clearance"] == 0.02
    assert hjzones.Zone(local).value_margin_per_clearance == 0.02
    with pytest.raises(ValueError, match="needs csv FILE"):
        hjzones.verify(zone_path, resume=True)

    def stop(d, n):
        raise ValueError("stop here")

    with pytest.raises(ValueError, match="stop here"):  # a callback's exception stops the job
        hjzones.verify(zone_path, trials=96, progress=stop)
    with pytest.raises(ValueError, match="is the input file"):
        hjzones.calibrate(zone_path, zone_path)
    with pytest.raises(ValueError, match="confirm_seed"):
        hjzones.calibrate(zone_path, str(tmp_path / "x.h5"), fit_seed=3, confirm_seed=3)


ROAD = os.path.join(DATA, "two_lane_road.xml")


def test_scene_columns_equal_the_command_lines_table(tiny):
    zone, d, _ = tiny
    # A margin that puts some objects in the tiny zone (its horizon is 1 s).
    cols = hjzones.scene(zone, ROAD, margin=17.0)
    subprocess.run([os.environ["HJZONES_CLI"], "scene", str(d / "tiny.h5"), ROAD, "--margin",
                    "17", "--out", str(d / "scene.csv")], check=True, capture_output=True)
    with open(d / "scene.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == len(cols["step"]) == 10 and list(rows[0]) == list(cols)
    assert {"zone", "neither"} <= set(cols["class"])
    for i, r in enumerate(rows):
        for name in ("step", "object"):
            assert int(r[name]) == cols[name][i]
        for name in ("type", "class", "off_grid_axis"):
            assert r[name] == cols[name][i]
        for name in ["x", "y", "ego_speed", "frame_heading", "value"] + zone.axis_names:
            got = cols[name][i]
            assert (r[name] == "" and math.isnan(got)) or float(r[name]) == pytest.approx(got)
    # Each row's value is the zone's at the row's joint coordinates.
    joint = np.column_stack([cols[a] for a in zone.axis_names])
    np.testing.assert_array_equal(zone.value(joint), cols["value"])
    with pytest.raises(RuntimeError, match="no obstacle has this id"):
        hjzones.scene(zone, ROAD, ego=999)


def test_frames_writes_the_command_lines_file(tmp_path):
    cli, py = str(tmp_path / "cli.jsonl"), str(tmp_path / "py.jsonl")
    subprocess.run([os.environ["HJZONES_CLI"], "frames", "--from", ROAD, "--out", cli,
                    "--seed", "3", "--miss-rate", "0.2"], check=True, capture_output=True)
    f = hjzones.frames(ROAD, py, seed=3, miss_rate=0.2)
    with open(cli, "rb") as a, open(py, "rb") as b:
        assert a.read() == b.read()
    with open(py) as lines:
        body = [json.loads(line) for line in lines][1:]
    assert f["frames"] == len(body) == 4
    assert f["objects"] == sum(len(x["objects"]) for x in body)
    assert f["detections"] == sum(len(x["detections"]) for x in body) > 0
    with pytest.raises(ValueError, match="miss_rate"):
        hjzones.frames(ROAD, py, miss_rate=2)
    with pytest.raises(ValueError, match="out '.*': is the input file"):
        hjzones.frames(ROAD, ROAD)


def test_filter_reports_what_the_command_line_reports(tiny):
    zone, d, _ = tiny
    frames = str(d / "frames.jsonl")
    hjzones.frames(ROAD, frames, seed=3)
    m = hjzones.filter(zone, frames, radius=30.0, margin=17.0)
    out = subprocess.run([os.environ["HJZONES_CLI"], "filter", str(d / "tiny.h5"), frames,
                          "--radius", "30", "--margin", "17"], check=True, capture_output=True,
                         text=True).stdout
    lines = {ln[:28].strip(): ln[28:].split() for ln in out.splitlines() if len(ln) > 28}
    for key, label in [("all", "all"), ("zone", "in the 90-degree turn zone"),
                       ("baseline", "in the baseline zone"), ("radius", "within 30 m")]:
        objects, matched, false_alarms = (int(x) for x in lines[label][:3])
        assert (m[key]["objects"], m[key]["matched"], m[key]["false_alarms"]) == \
            (objects, matched, false_alarms), key
    assert m["frames"] == 4 and m["zone"]["objects"] > 0 and m["detector"].startswith("simulated")
    a = m["all"]
    assert a["recall"] == pytest.approx(a["matched"] / a["objects"])


def test_nonsense_arguments_are_refused_as_on_the_command_line(tiny, tmp_path):
    """The library's checks, shared with the command line (docs/reliability.md, second table)."""
    zone, d, _ = tiny
    s = random_states(zone, 5000, 4)
    for threads in (-1, 1025, 100000):
        with pytest.raises(ValueError, match=r"threads = -?\d+ must be in \[0, 1024\]"):
            zone.value(s, threads=threads)
        with pytest.raises(ValueError, match="threads"):
            zone.verdict(s, threads=threads)
        with pytest.raises(ValueError, match="threads"):
            hjzones.scene(zone, ROAD, threads=threads)
    for margin in (math.nan, math.inf, -math.inf):
        with pytest.raises(ValueError, match="must be a finite number"):
            zone.verdict(s[0], margin=margin)
        with pytest.raises(ValueError, match="must be a finite number"):
            zone.verdict(s, margin=margin)
        with pytest.raises(ValueError, match="must be a finite number"):
            hjzones.scene(zone, ROAD, margin=margin)
    # A heading far beyond its range holds no angle: off the grid (1e25 crashed the interpreter).
    for far in (1e25, -3e18):
        x = s[0].copy()
        x[3] = far
        assert math.isnan(zone.value(x))
        assert zone.verdict(x) == hjzones.Verdict.OFF_GRID
        assert np.isnan(zone.value(np.tile(x, (5000, 1)))).all()
    # compute checks its output as the command line does: never over its own scenario.
    scenario = tmp_path / "s.toml"
    scenario.write_text(TINY)
    with pytest.raises(ValueError, match="is the input file"):
        hjzones.compute(str(scenario), str(scenario))
    assert scenario.read_text() == TINY
    with pytest.raises(ValueError, match="threads"):
        hjzones.compute(str(scenario), str(tmp_path / "z.h5"), threads=-2)
    # Inputs without line ends, directories, a number beyond a double: named, not endless.
    with pytest.raises(RuntimeError, match="a line longer than"):
        hjzones.filter(zone, "/dev/zero")
    with pytest.raises(RuntimeError, match="is a directory"):
        hjzones.scene(zone, str(tmp_path))
