"""The Python package against the library and the CLI: the same answers, the same reports, the
library's sentences as exceptions, no crash on damaged files, and the GIL released while comply
works."""

import json
import subprocess
import sys
import threading
import time
import warnings

import numpy as np

import pytest

import comply


def sensed_wrenches(cmap, n, seed=7):
    """`n` wrenches a sensor could read: the map's representative wrenches plus noise of up to
    twice the sensor radius, and every 10th one far from every state."""
    points, _ = cmap.points()
    rng = np.random.default_rng(seed)
    w = points[rng.integers(0, len(points), n)] + rng.uniform(-0.8, 0.8, (n, 6)) * [1, 1, 1, 0.02, 0.02, 0.02]
    w[::10] += rng.uniform(-60, 60, (len(w[::10]), 6))
    return w


def cli_hit(cli, path, w):
    return json.loads(cli("query", path, "--wrench", ",".join(repr(float(x)) for x in w), "--json"))


def test_query_batch_equals_per_row_query_and_the_cli(block_map, cli):
    path, cmap = block_map
    w = sensed_wrenches(cmap, 3000)
    batch = cmap.query_batch(w)
    assert set(batch) == {"state", "twist", "distance", "inside", "ambiguous", "candidates", "weights"}
    assert batch["twist"].shape == (3000, 6) and batch["candidates"].shape == (3000, 8)
    kinds = {"inside": 0, "outside": 0, "none": 0}
    for i, row in enumerate(w):
        hit = cmap.query(row)
        if hit is None:
            kinds["none"] += 1
            assert batch["state"][i] == -1 and np.isnan(batch["distance"][i])
            assert np.isnan(batch["twist"][i]).all() and (batch["candidates"][i] == -1).all()
            continue
        kinds["inside" if hit.inside else "outside"] += 1
        assert batch["state"][i] == hit.state
        assert batch["distance"][i] == hit.distance
        assert (batch["inside"][i], batch["ambiguous"][i]) == (hit.inside, hit.ambiguous)
        if hit.twist is None:
            assert np.isnan(batch["twist"][i]).all()
        else:
            assert [float(x) for x in batch["twist"][i]] == hit.twist
        n = len(hit.candidates)
        assert [(int(s), float(x)) for s, x in zip(batch["candidates"][i, :n], batch["weights"][i, :n])] == hit.candidates
        assert (batch["candidates"][i, n:] == -1).all()
    assert all(kinds.values()), f"the wrenches exercise every answer: {kinds}"

    # The CLI's `query --json` on the same file gives the same answers (a sample of rows: one
    # process each).
    for i in range(0, 3000, 75):
        want = cli_hit(cli, path, w[i])
        hit = cmap.query(w[i])
        if hit is None:
            assert want["state"] is None and batch["state"][i] == -1
            continue
        assert want["state"] == hit.state == batch["state"][i]
        assert want["key"] == hit.key
        assert want["velocity"] == hit.twist
        assert want["distance"] == hit.distance
        assert (want["inside"], want["cone"], want["ambiguous"]) == (hit.inside, hit.cone, hit.ambiguous)
        assert want["resolution"] == hit.resolution
        assert (want["command"], want["next"]) == (hit.command, hit.next)
        assert [(c["state"], c["weight"]) for c in want["candidates"]] == hit.candidates


def test_query_batch_takes_any_float64_layout_and_refuses_what_is_no_wrench(block_map):
    _, cmap = block_map
    w = sensed_wrenches(cmap, 500)
    strided = np.asfortranarray(w)
    assert (cmap.query_batch(strided)["state"] == cmap.query_batch(w)["state"]).all()
    assert cmap.query_batch(np.zeros((0, 6)))["state"].shape == (0,)
    with pytest.raises(comply.BadInput, match=r"\(N, 6\)"):
        cmap.query_batch(np.zeros((4, 5)))
    bad = w.copy()
    bad[17, 3] = np.nan
    with pytest.raises(comply.BadInput, match="row 17"):
        cmap.query_batch(bad)
    with pytest.raises(comply.BadInput, match="six numbers"):
        cmap.query([1.0, 2.0])
    with pytest.raises(comply.BadInput, match="finite"):
        cmap.query([0, 0, float("inf"), 0, 0, 0])


def test_the_readme_wrench_is_the_line_contact(block_map):
    _, cmap = block_map
    hit = cmap.query([0.0, 0.0, 9.32, 0.0, 0.126, 0.0])
    # By key: ids are ranks by count (the goal, the peg's edge -x-z on the block, is 3 since
    # states are principal contacts).
    assert hit is not None and hit.key == "s274209626b" and hit.inside and hit.command == "track"
    assert hit.twist is not None and abs(hit.twist[0] - 1.0) < 1e-9
    assert f"Hit(state={hit.state}" in repr(hit)


def test_sample_equals_the_cli_report_for_the_same_seed(block_task, cli, tmp_path, root):
    report = block_task.sample(samples=30_000, seed=11, backend="cpu")
    out = tmp_path / "report.json"
    cli("sample", root / "tasks" / "block_tracking.toml", "--samples", 30_000, "--seed", 11, "--backend", "cpu", "--report", out)
    want = json.loads(out.read_text())
    # Wall times differ from run to run; everything else is the run's.
    assert set(report) == set(want)
    assert set(report["timing"]) == set(want["timing"])
    report.pop("timing"), want.pop("timing")
    assert report == want
    assert report["samples"] == 30_000 and report["seed"] == 11
    assert block_task.sample(samples=30_000, seed=12, backend="cpu")["states"] != report["states"]


def test_bad_input_raises_badinput_with_the_file_line_and_key(tmp_path, root):
    text = (root / "tasks" / "block_tracking.toml").read_text()
    lines = text.splitlines()
    line = next(i for i, l in enumerate(lines, 1) if l.startswith("travel"))
    bad = tmp_path / "bad.toml"
    bad.write_text(text.replace("travel = 0.02", "travel = -0.02"))
    with pytest.raises(comply.BadInput) as e:
        comply.Task.load(bad)
    assert f"{bad}:{line}:" in str(e.value) and "`motion.travel`" in str(e.value)
    assert isinstance(e.value, comply.Error)
    with pytest.raises(comply.BadInput) as e:
        comply.Task.from_toml(text.replace("travel = 0.02", "travel = 'far'"), root / "tasks")
    assert f":{line}:" in str(e.value) and "motion.travel" in str(e.value) and "<task text>" in str(e.value)
    with pytest.raises(comply.BadInput, match="no-such.toml"):
        comply.Task.load(tmp_path / "no-such.toml")
    with pytest.raises(comply.BadInput, match="backend `tpu`"):
        comply.Task.load(root / "tasks" / "block_tracking.toml").sample(samples=10, backend="tpu")
    with pytest.raises(comply.BadInput, match="travel"):
        comply.Task.load(bad).sample()


def test_a_damaged_map_raises_and_never_crashes_the_interpreter(block_map, tmp_path):
    path, _ = block_map
    data = path.read_bytes()
    damaged = {
        "empty": b"",
        "text": b"not a compliance map\n",
        "cut": data[: len(data) // 2],
        "header": data[:12],
        "flipped": data[:100] + bytes([data[100] ^ 0xFF]) + data[101:],
        "tail": data[:-8] + bytes(8),
    }
    for name, body in damaged.items():
        p = tmp_path / f"{name}.cmap"
        p.write_bytes(body)
        with pytest.raises(comply.BadInput) as e:
            comply.Map.read(p)
        assert str(p) in str(e.value), name
    with pytest.raises(comply.BadInput, match="missing.cmap"):
        comply.Map.read(tmp_path / "missing.cmap")
    # In a fresh interpreter too: an exception, exit status 1, not a signal.
    p = tmp_path / "flipped.cmap"
    code = f"import comply\ntry:\n    comply.Map.read({str(p)!r})\nexcept comply.BadInput as e:\n    print('raised', e)\n    raise SystemExit(3)\n"
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 3, done.stderr
    assert "raised" in done.stdout


def test_the_gil_is_released_while_building(block_task):
    ticks = []
    stop = threading.Event()

    def count():
        while not stop.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    counter = threading.Thread(target=count)
    counter.start()
    try:
        time.sleep(0.05)
        start = time.perf_counter()
        block_task.build(samples=600_000, backend="cpu")
        end = time.perf_counter()
    finally:
        stop.set()
        counter.join()
    took = end - start
    assert took > 0.2, f"the build took {took:.3f} s: too short to tell"
    # The other thread ran throughout the build's middle half: it would not run at all there if
    # the build held the GIL.
    middle = [t for t in ticks if start + 0.25 * took < t < start + 0.75 * took]
    assert len(middle) >= 0.5 * took / 0.001 * 0.2, f"{len(middle)} ticks in {0.5 * took:.3f} s"


def test_simulate_returns_the_campaign_report(block_task, block_map):
    _, cmap = block_map
    report = block_task.simulate(cmap, trials=8)
    assert report["format"] == "comply-sim/1" and report["trials"] == 8
    assert 0.0 <= report["success_rate"] <= 1.0
    assert report["map"] == "map"
    baseline = block_task.simulate(None, trials=4)
    assert (baseline["map"], baseline["controller"]) == ("none", "push")
    spiral = block_task.simulate(trials=4, baseline="spiral")
    assert spiral["controller"] == "spiral" and spiral["seed"] == baseline["seed"]
    tilt = block_task.simulate(trials=4, baseline="tilt")
    assert tilt["controller"] == "tilt" and tilt["seed"] == baseline["seed"]
    with pytest.raises(comply.BadInput, match="wiggle"):
        block_task.simulate(trials=1, baseline="wiggle")
    other = comply.Task.load(block_task.file.parent / "peg_in_hole.toml")
    with pytest.raises(comply.BadInput, match="another task"):
        other.simulate(cmap, trials=1)


def test_simulate_at_another_friction_keeps_the_map(block_task, block_map):
    _, cmap = block_map
    rough = block_task.simulate(cmap, trials=4, friction=0.3)
    assert rough["friction"] == 0.3 and rough["trials"] == 4
    assert block_task.simulate(cmap, trials=1)["friction"] == 0.0
    assert "jammed" in rough["failures"]
    with pytest.raises(comply.BadInput, match="friction"):
        block_task.simulate(cmap, trials=1, friction=-0.1)


def test_build_report_and_map_metadata(block_task):
    cmap = block_task.build(samples=5_000, backend="cpu")
    report = cmap.report
    assert report["format"] == "comply-report/2" and report["samples"] == 5_000
    assert report["map"]["entries"] == cmap.entries
    assert cmap.task == "block-tracking"
    assert [s["id"] for s in cmap.states()] == [s["id"] for s in report["states"]]
    with pytest.raises(comply.BadInput, match="cell"):
        block_task.build(samples=5_000, backend="cpu", cell=-1.0)


def test_features_equal_the_cli_and_name_every_contact_label(block_task, cli, root, block_map):
    features = block_task.features()
    assert features == json.loads(cli("features", root / "tasks" / "block_tracking.toml", "--json"))
    labels = {f["label"] for f in features}
    top = next(f for f in features if f["label"] == "block:+z")
    assert top["kind"] == "face" and top["normal"] == [0.0, 0.0, 1.0] and not top["moving"]
    # Every contact of every state names listed features.
    for state in block_map[1].states():
        for contact in state["contacts"]:
            for label in contact.replace(" x ", " / ").split(" / "):
                assert label in labels, label


def test_a_repaired_mesh_is_noted_on_the_task(root):
    parts = root / "tasks" / "parts"
    text = f"""
name = "rect-peg-in-tray"
[moving]
name = "peg"
shape = {{ mesh = "{parts / 'rect_peg.obj'}" }}
pose = {{ position = [0.020, 0.020, 0.014] }}
[[fixed]]
name = "tray"
shape = {{ mesh = "{parts / 'rect_tray.obj'}" }}
[motion]
direction = [0.0, 0.0, -1.0]
travel = 0.02
[uncertainty]
position = 0.001
orientation = 0.02
velocity = 0.02
force = 0.5
[contact]
tolerance = 0.0002
applied_force = 10.0
length_scale = 0.05
"""
    # The tray is not convex: it is used as its own surface, with no warning.
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        task = comply.Task.from_toml(text, str(root))
    assert [f["label"] for f in task.features() if f["label"] == "tray:f5"] == ["tray:f5"]
    assert task.notes == [f"`{parts / 'rect_tray.obj'}`: split 18 triangles at T-junctions"]
    assert comply.Task.load(root / "tasks" / "block_tracking.toml").notes == []


def test_pictures_are_the_bytes_the_cli_writes(block_task, cli, tmp_path, root):
    report = block_task.sample(samples=3000, backend="cpu")
    png = block_task.draw_states(report, top=4)
    assert png[:4] == b"\x89PNG"
    path = tmp_path / "r.json"
    path.write_text(json.dumps(report))
    out = tmp_path / "s.svg"
    cli("plot", path, "--states", out, "--task", root / "tasks" / "block_tracking.toml", "--top", "4")
    assert block_task.draw_states(report, top=4, format="svg") == out.read_bytes()
    gif = block_task.animate(trial=1)
    assert gif[:6] == b"GIF89a"
    anim = tmp_path / "a.gif"
    cli("simulate", root / "tasks" / "block_tracking.toml", "--baseline", "push", "--trials", "2", "--trial", "1", "--animate", anim)
    assert gif == anim.read_bytes()
    with pytest.raises(comply.BadInput, match="png"):
        block_task.draw_states(report, format="jpg")
    with pytest.raises(comply.BadInput, match="not a run of"):
        comply.Task.load(root / "tasks" / "cube_on_plane.toml").draw_states(report)
