"""The Python tour of docs/queries.md run as a user runs it, on inputs small enough for a test:
the tiny turn stretched to 4 s (so that its turn completes and calibrate has runs), the tests'
two-lane road for the CommonRoad scene, fewer trials. Each replacement names text the snippet
must hold, so a snippet that drifts from the API, or from this list, fails here."""
import os
import subprocess
import sys

DOCS = os.path.join(os.path.dirname(__file__), "..", "..", "docs")
DATA = os.path.join(os.path.dirname(__file__), "..", "..", "tests", "data")


def python_block(doc, first_lines):
    with open(os.path.join(DOCS, doc)) as f:
        text = f.read()
    begin = text.index("```python\n" + first_lines) + len("```python\n")
    return text[begin:text.index("```", begin)]


def test_queries_tour_runs(tmp_path):
    with open(os.path.join(DATA, "tiny_turn.toml")) as f:
        tiny = f.read()
    (tmp_path / "turn.toml").write_text(
        tiny.replace("horizon = 1.0", "horizon = 4.0").replace("points = 9", "points = 5")
        .replace("points = 6", "points = 4"))
    code = python_block("queries.md", "import numpy as np\nimport hjzones\n")
    for text, small in [
        ("scenarios/turn90_demo.toml", "turn.toml"),
        ("ZAM_Tjunction-1_97_T-1.xml", os.path.join(DATA, "two_lane_road.xml")),
        ('progress=lambda phase, t, horizon: print(phase, t, "of", horizon)',
         "progress=lambda phase, t, horizon: None"),
        ("trials=2000", "trials=96"),
        ("states=500", "states=6"),
        ('hjzones.calibrate("turn.h5", "calibrated.h5")',
         'hjzones.calibrate("turn.h5", "calibrated.h5", trials=96, states=6, confirm_states=6)'),
    ]:
        assert text in code, f"docs/queries.md's Python tour no longer holds {text!r}"
        code = code.replace(text, small)
    (tmp_path / "tour.py").write_text(code)
    run = subprocess.run([sys.executable, "tour.py"], cwd=tmp_path, capture_output=True,
                         text=True, timeout=300)
    assert run.returncode == 0, run.stderr[-3000:]
    for written in ("turn.h5", "trials.csv", "ce.csv", "calibrated.h5", "frames.jsonl"):
        assert (tmp_path / written).stat().st_size > 0, written
