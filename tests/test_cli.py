# SPDX-License-Identifier: MIT
"""The command line a new user meets: one-line errors, progress off a terminal, the demo's log,
`view` without a display, and the pictures of a run."""

from __future__ import annotations

import io
import json
import os
import subprocess
import sys

import numpy as np

from cnnslam.cli import _Progress
from cnnslam.io.ply import write_ply
from cnnslam.io.trajectory import write_kitti_poses


def _cli(*args, env=None):
    return subprocess.run(
        [sys.executable, "-m", "cnnslam.cli", *args],
        capture_output=True,
        text=True,
        timeout=120,
        env=env,
    )


def _one_line_error(r) -> str:
    """The message of a run that failed as the user's mistake: exit 1, one line on stderr."""
    assert r.returncode == 1, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1, r.stderr
    assert lines[0].startswith("cnnslam: error: ")
    return lines[0]


# ---- bad paths -------------------------------------------------------------------------------


def test_an_output_that_is_a_file_is_a_one_line_error(tmp_path):
    f = tmp_path / "taken"
    f.write_text("")
    for args in (
        ("map", str(tmp_path / "log.mcap"), "-o", str(f)),
        ("demo", "-o", str(f)),
        ("demo", "-o", str(f / "deeper")),
    ):
        line = _one_line_error(_cli(*args))
        assert str(f) in line and "expected a results folder" in line, args
    line = _one_line_error(_cli("simulate", "-o", str(f / "x.mcap"), "--seconds", "1"))
    assert f"but {f} is a file" in line
    line = _one_line_error(_cli("simulate", "-o", str(tmp_path), "--seconds", "1"))
    assert "expected a file to write, found a folder" in line
    assert f.read_text() == ""  # nothing written over it


def test_a_missing_log_gets_one_message_from_info_and_map(tmp_path):
    log = tmp_path / "nolog.mcap"
    info = _one_line_error(_cli("info", str(log)))
    # map: the same words, and no empty progress bar before them
    mapped = _one_line_error(_cli("map", str(log), "-o", str(tmp_path / "out")))
    assert info == mapped == f"cnnslam: error: {log}: log not found"


# ---- progress --------------------------------------------------------------------------------


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_progress_off_a_terminal_is_a_line_every_ten_percent():
    out = io.StringIO()
    bar = _Progress("map", stream=out)
    for k in range(1, 121):
        bar(k, 120)
    bar.close()
    lines = out.getvalue().splitlines()
    assert "\r" not in out.getvalue()
    assert lines[0] == "map: 1/120 scans (1 %)" and lines[-1] == "map: 120/120 scans (100 %)"
    assert [int(x.split("(")[1].split()[0]) for x in lines[1:]] == list(range(10, 101, 10))
    # Without a total: a line every 100 units.
    out = io.StringIO()
    bar = _Progress("dataset", unit="seq", stream=out)
    for k in range(1, 251):
        bar(k)
    assert out.getvalue().splitlines() == [
        "dataset: 1 seqs",
        "dataset: 100 seqs",
        "dataset: 200 seqs",
    ]


def test_progress_draws_nothing_before_its_first_call():
    for stream in (io.StringIO(), _Terminal()):
        bar = _Progress("map", stream=stream)
        bar.close()  # an error before the first scan: no empty bar
        assert stream.getvalue() == ""
    term = _Terminal()
    bar = _Progress("map", stream=term)
    bar(3, 10)
    assert "map:" in term.getvalue() and "3/10" in term.getvalue()  # a tqdm bar on a terminal
    bar.close()


# ---- the demo's log --------------------------------------------------------------------------


def test_demo_simulates_again_only_when_its_settings_change(tmp_path, monkeypatch):
    from cnnslam.demo import SETTINGS_NAME, DemoSettings, demo_log

    made = []

    def fake_simulate(path, **kw):
        made.append(kw["seconds"])
        path.write_bytes(b"log")

    monkeypatch.setattr("cnnslam.simulation.simulate_log", fake_simulate)
    assert demo_log(tmp_path, DemoSettings(seconds=12.0))[1] is True
    assert demo_log(tmp_path, DemoSettings(seconds=12.0))[1] is False  # reused
    assert demo_log(tmp_path, DemoSettings(seconds=3.0))[1] is True  # --seconds 3: a new log
    assert made == [12.0, 3.0]
    assert json.loads((tmp_path / SETTINGS_NAME).read_text())["seconds"] == 3.0
    # A log without its record (an older demo, or a simulation cut short) is made again.
    (tmp_path / SETTINGS_NAME).unlink()
    assert demo_log(tmp_path, DemoSettings(seconds=3.0))[1] is True
    assert made == [12.0, 3.0, 3.0]


# ---- view and the pictures -------------------------------------------------------------------


def _results(folder, with_picture=True):
    folder.mkdir()
    rng = np.random.default_rng(0)
    xyz = rng.uniform(-5, 5, (200, 3)).astype(np.float32)
    write_ply(folder / "map.ply", xyz, intensity=np.ones(200, np.float32))
    T = np.tile(np.eye(4), (5, 1, 1))
    T[:, 0, 3] = np.arange(5.0)
    write_kitti_poses(folder / "poses_kitti.txt", T)
    if with_picture:
        (folder / "map_topview.png").write_bytes(b"\x89PNG")
    return folder


def test_view_needs_a_results_folder_with_a_map(tmp_path):
    line = _one_line_error(_cli("view", str(tmp_path / "nothing")))
    assert "nothing: expected a results folder of `cnnslam map`, found nothing" in line
    (tmp_path / "empty").mkdir()
    line = _one_line_error(_cli("view", str(tmp_path / "empty")))
    assert "map.ply: no map there" in line


def test_view_without_a_display_names_the_top_view(tmp_path):
    out = _results(tmp_path / "out")
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    line = _one_line_error(_cli("view", str(out), env=env))
    assert "no display" in line and str(out / "map_topview.png") in line


def test_top_view_colours_the_map_by_height_and_draws_both_paths(tmp_path):
    """A map whose left half is 0 m high and right half 3 m: dark violet left, yellow right,
    as its colour bar goes; the estimate solid red, the ground truth dashed black beside it."""
    from cnnslam.topview import (
        ESTIMATE_RGB,
        MARGIN_PX,
        picture_frame,
        top_view,
        top_view_image,
        viridis,
    )  # fmt: skip

    t = np.linspace(0.0, 1.0, 50)
    gt = np.tile(np.eye(4), (50, 1, 1))
    gt[:, 0, 3], gt[:, 1, 3] = 40 * t, 5.0
    est = gt.copy()
    est[:, 1, 3] -= 4 * t  # 4 m apart at the end
    gx, gy = np.meshgrid(np.arange(0, 40, 0.03), np.arange(-10, 10, 0.03))  # a dense map
    xyz = np.column_stack([gx.ravel(), gy.ravel(), np.where(gx.ravel() > 20, 3.0, 0.0)])
    pic = np.asarray(top_view_image(est, xyz, gt)).astype(int)
    frame = picture_frame(est, gt, xyz)
    assert pic.shape[:2] == (MARGIN_PX[1] + frame.h + MARGIN_PX[3], 1000)

    def at(x, y):
        c, r = frame.px(np.array([[x, y]]))[0] + MARGIN_PX[:2]
        return pic[int(r), int(c)]

    def near(rgb, ref, tol=40):
        return np.abs(np.asarray(rgb) - ref).max() <= tol

    low, high = viridis(np.array([0.0, 1.0]))
    assert near(at(8, -6), low) and near(at(32, -6), high)
    ends = est[40:45, :2, 3]  # away from the start's dot
    assert all(near(at(x, y), ESTIMATE_RGB) for x, y in ends)
    along = np.array([at(x, 5.0) for x in np.linspace(22, 38, 160)])
    black = np.abs(along).max(axis=1) < 60
    assert 0.3 < black.mean() < 0.8  # dashes and gaps
    bar_x = MARGIN_PX[0] + frame.w + 22 + 8
    bar = pic[MARGIN_PX[1] : MARGIN_PX[1] + frame.h, bar_x]
    coloured = bar[np.abs(bar - 255).max(axis=1) > 30]
    assert near(coloured[2], high) and near(coloured[-3], low)  # high at the top
    top_view(tmp_path / "tv.png", est, xyz, gt)
    assert (tmp_path / "tv.png").read_bytes()[:4] == b"\x89PNG"
    assert [p.name for p in tmp_path.iterdir()] == ["tv.png"]  # written atomically


def test_the_top_view_scale_is_viridis():
    import matplotlib

    from cnnslam.topview import viridis

    v = np.linspace(0.0, 1.0, 256)
    ref = matplotlib.colormaps["viridis"](v)[:, :3] * 255
    assert np.abs(viridis(v).astype(float) - ref).max() <= 6.5
    assert (viridis(np.array([-1.0, np.nan, 2.0])) == viridis(np.array([0.0, 0.0, 1.0]))).all()


def test_the_readme_eval_example_says_its_note_once(tmp_path):
    gt = np.tile(np.eye(4), (60, 1, 1))
    gt[:, 0, 3] = np.arange(60.0)
    est = gt.copy()
    est[:, 0, 3] *= 1.01
    write_kitti_poses(tmp_path / "gt.txt", gt)
    write_kitti_poses(tmp_path / "est.txt", est)
    r = _cli(
        "eval", str(tmp_path / "est.txt"), str(tmp_path / "gt.txt"),
        "--frame", "lidar", "--plots", str(tmp_path / "plots"), "--json", str(tmp_path / "e.json"),
    )  # fmt: skip
    assert r.returncode == 0, r.stderr
    both = r.stdout + r.stderr
    assert "WARNING" not in r.stderr
    assert both.count("without calibration") == 1 and both.count("shortest segment") == 1
    assert (
        not (tmp_path / "summary.md").exists() and not (tmp_path / "plots" / "summary.md").exists()
    )
