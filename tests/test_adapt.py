# SPDX-License-Identifier: MIT
"""`cnnslam adapt`: fine-tuning on a log's own poses lowers the held-out error; the network written
is chosen on the validation frames, never on the held-out ones; the checkpoint records what it was
adapted on; bad logs and another sensor's logs are refused by name."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import torch

from cnnslam.errors import InputError
from cnnslam.io.registry import open_log
from cnnslam.io.trajectory import read_kitti_poses, read_tum, write_tum
from cnnslam.nn.checkpoint import describe, load_checkpoint, save_checkpoint
from cnnslam.nn.parts import NetConfig
from cnnslam.nn.regression import OdometryNet
from cnnslam.simulation import simulate_log
from cnnslam.training.adapt import adapt

ENC16 = {"n_rings": 16, "resolution_deg": 1.0, "height_norm_m": 3.0, "min_depth_m": 1.0}


def _tiny_base(path: Path, rings: int = 16) -> Path:
    """An untrained small CNN-t (it reads every step as about zero) to adapt from."""
    torch.manual_seed(0)
    cfg = NetConfig(
        kind="t", n_previous=1, n_rings=rings, channels=[4, 8, 8], hidden=16, dropout=0.0,
        batch_norm=True,
    )  # fmt: skip
    save_checkpoint(path, OdometryNet(cfg), {**ENC16, "n_rings": rings}, {"epoch": 0})
    return path


def _ground_truth_results(log: Path, out: Path, keep: slice = slice(None)) -> Path:
    """A results folder whose poses are the simulator's ground truth: labels known exactly."""
    stamps = np.array([s.stamp_ns for s in open_log(log)], dtype=np.int64)
    poses = read_kitti_poses(log.with_name(log.stem + ".gt_kitti.txt"))
    out.mkdir(parents=True, exist_ok=True)
    write_tum(out / "poses_tum.txt", stamps[keep], poses[keep])
    return out


@pytest.fixture(scope="module")
def vlp16_log(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("adapt") / "drive.mcap"
    simulate_log(path, world="country", sensor="vlp16", seconds=7.0, seed=4)
    return path


def test_adapting_on_known_labels_lowers_the_held_out_error(vlp16_log, tmp_path):
    base = _tiny_base(tmp_path / "base.pt")
    labels = _ground_truth_results(vlp16_log, tmp_path / "labels")
    out = tmp_path / "mine.pt"
    kw = {"from_dirs": [labels], "base": base, "refiner": False, "lr": 1e-2, "max_epochs": 15}
    result = adapt([vlp16_log], out, minutes=5.0, **kw)
    before, after = result.held_out["before"], result.held_out["after"]
    assert result.n_rings == 16 and result.held_out["frames"] == 14  # 20 % of 70 scans
    assert before["median_pct"] > 80  # the untrained base reads about zero
    assert after["mean_m"] < 0.75 * before["mean_m"]  # 1.23 -> 0.81 m when written
    rec = load_checkpoint(out).meta["adapted"]
    assert rec["n_rings"] == 16 and rec["logs"][0]["name"] == "drive.mcap"
    assert rec["logs"][0]["trained"] == 50 and rec["logs"][0]["validation"] == 6
    assert rec["refiner"] is None and rec["chosen"] == result.chosen
    assert rec["held_out"]["after"]["mean_m"] == pytest.approx(after["mean_m"])
    text = describe(out)
    assert "Adapted:" in text and "drive.mcap: 70 frames, 50 trained on, 14 held out" in text
    # Run again: labels, encodings and the spent budget are reused, the same network comes out.
    again = adapt([vlp16_log], out, minutes=5.0, **kw)
    assert again.held_out["after"] == result.held_out["after"]


def test_the_network_is_chosen_on_validation_never_on_the_held_out_frames(vlp16_log, tmp_path):
    from cnnslam.training.adapt import _chosen

    base = _tiny_base(tmp_path / "base.pt")
    labels = _ground_truth_results(vlp16_log, tmp_path / "labels")
    # The same labels but the held-out end's steps twice as long: nothing trained or chosen on
    # may change, only the held-out figures.
    stamps_s, poses = read_tum(labels / "poses_tum.txt")
    wrong = poses.copy()
    p0 = poses[-14, :3, 3]
    wrong[-14:, :3, 3] = p0 + 2.0 * (poses[-14:, :3, 3] - p0)
    (tmp_path / "wrong").mkdir()
    write_tum(
        tmp_path / "wrong" / "poses_tum.txt", np.round(stamps_s * 1e9).astype(np.int64), wrong
    )
    kw = {"base": base, "refiner": False, "lr": 1e-2, "max_epochs": 6}
    runs = {}
    for name in ("labels", "wrong"):
        out = tmp_path / name / "m.pt"
        runs[name] = adapt([vlp16_log], out, minutes=5.0, from_dirs=[tmp_path / name], **kw)
    a, b = runs["labels"], runs["wrong"]
    assert a.chosen == b.chosen and a.chosen["frames"] == 6 and a.chosen["epochs"] == 6
    assert b.held_out["after"]["mean_m"] > a.held_out["after"]["mean_m"] + 0.3
    wa, wb = (load_checkpoint(tmp_path / n / "m.pt").state_dict for n in ("labels", "wrong"))
    for k, v in wa.items():
        torch.testing.assert_close(v, wb[k], atol=0, rtol=0)
    # The choice: the lowest validation error over the epochs, raw or averaged weights.
    (run,) = (tmp_path / "labels" / "m.pt.work").glob("cnn_t-*")
    h = load_checkpoint(run / "last.pt").meta["history"]
    low = min(min(r["val_t_err_m"], r["ema_val_t_err_m"]) for r in h)
    assert a.chosen["val_t_err_m"] == pytest.approx(low, abs=1e-5)
    _, rec = _chosen(run, [])
    assert rec["epoch"] == a.chosen["epoch"]
    trained_on = load_checkpoint(tmp_path / "labels" / "m.pt").meta["train_config"]["data"]
    assert all(v.endswith("-val.images.npy") for v in trained_on["val"])
    assert trained_on["strides"] == [1, 2]  # also pairs two frames apart


def test_a_model_adapted_for_another_beam_count_is_refused_by_name(vlp16_log, tmp_path):
    from cnnslam.config import load_config
    from cnnslam.pipeline import Mapper

    out = tmp_path / "hdl.pt"
    net = OdometryNet(NetConfig(kind="t", n_previous=1, n_rings=64, channels=[4, 8, 8], hidden=16))
    rec = {"n_rings": 64, "sensor": ["64 beams, rings from ring field"], "refiner": None}
    save_checkpoint(out, net, {**ENC16, "n_rings": 64}, {"adapted": rec})
    cfg = load_config(None, {"model": {"checkpoint": str(out)}, "input": {"max_scans": 3}})
    with pytest.raises(InputError, match=r"hdl\.pt: adapted for 64-beam scans .* has 16 beams"):
        Mapper(cfg, vlp16_log, tmp_path / "res").run()


def test_an_adapted_model_brings_its_own_refiner_or_none(tmp_path):
    from cnnslam.config import ModelConfig
    from cnnslam.errors import CheckpointError
    from cnnslam.odometry import translation_model, translation_refiner

    out = _tiny_base(tmp_path / "mine.pt")
    ckpt = load_checkpoint(out)
    net = OdometryNet(NetConfig(**ckpt.net_config))
    save_checkpoint(out, net, ckpt.encoder, {"adapted": {"refiner": None, "n_rings": 16}})
    cfg = ModelConfig(checkpoint=str(out))
    assert translation_refiner(cfg, translation_model(cfg)) is None  # not the shipped 64-ring one
    save_checkpoint(out, net, ckpt.encoder, {"adapted": {"refiner": "mine.refine.pt"}})
    with pytest.raises(CheckpointError, match=r"mine\.refine\.pt: the refiner of the adapted"):
        translation_refiner(cfg, translation_model(cfg))
    save_checkpoint(tmp_path / "mine.refine.pt", net, ckpt.encoder, {"adapted": {}})
    refiner = translation_refiner(cfg, translation_model(cfg))
    assert refiner is not None and refiner.path.name == "mine.refine.pt"


def test_short_or_motionless_logs_are_refused(vlp16_log, tmp_path):
    base = _tiny_base(tmp_path / "base.pt")
    short = _ground_truth_results(vlp16_log, tmp_path / "short", slice(0, 15))
    with pytest.raises(InputError, match=r"drive\.mcap: 15 scans, too short to adapt on"):
        adapt([vlp16_log], tmp_path / "a.pt", from_dirs=[short], base=base)
    still = tmp_path / "still"
    still.mkdir()
    stamps = np.array([s.stamp_ns for s in open_log(vlp16_log)], dtype=np.int64)
    write_tum(still / "poses_tum.txt", stamps, np.tile(np.eye(4), (len(stamps), 1, 1)))
    with pytest.raises(InputError, match=r"drive\.mcap: no usable motion \(0\.0 m over 70"):
        adapt([vlp16_log], tmp_path / "b.pt", from_dirs=[still], base=base)
    with pytest.raises(InputError, match="no poses_tum.txt"):
        adapt([vlp16_log], tmp_path / "c.pt", from_dirs=[tmp_path], base=base)


def test_cli_adapt_and_info(vlp16_log, tmp_path, monkeypatch):
    from typer.testing import CliRunner

    from cnnslam.cli import app
    from cnnslam.training import adapt as adapt_module

    base = _tiny_base(tmp_path / "base.pt")
    labels = _ground_truth_results(vlp16_log, tmp_path / "labels")
    real = adapt_module.adapt  # the CLI's call, with the tiny base (the shipped one is 64 rings)
    monkeypatch.setattr(
        adapt_module, "adapt", lambda *a, **k: real(*a, base=base, max_epochs=1, **k)
    )
    monkeypatch.chdir(tmp_path)  # a relative output and work folder, as users type them
    r = CliRunner().invoke(
        app,
        ["adapt", str(vlp16_log), "-o", "m.pt", "--minutes", "0.05", "--from", str(labels)],
    )  # fmt: skip
    assert r.exit_code == 0, r.output
    assert "held-out 14 frames" in r.output and "--model" in r.output
    r = CliRunner().invoke(app, ["info", str(tmp_path / "m.pt")])
    assert r.exit_code == 0 and "16 beams" in r.output and "Held out:   14 frames" in r.output
    assert "Chosen:     epoch 1 of 1" in r.output and "Refiner:    none" in r.output
    meta = json.loads(json.dumps(load_checkpoint(tmp_path / "m.pt").meta))  # plain JSON
    assert 0 < meta["adapted"]["minutes"] < 1  # one short epoch


def test_a_log_without_labels_is_mapped_and_adapts_the_shipped_cnn_of_its_beam_count(
    vlp16_log, tmp_path, caplog
):
    # No results folder: adapt maps the log itself (registration-refined) for its labels. The
    # shipped 16-beam CNN-t is the starting point, the whole network goes on learning; from the
    # 64-beam one, only its convolutions carry over and "before" is constant velocity.
    from cnnslam.nn import shipped

    out = tmp_path / "v16.pt"
    result = adapt([vlp16_log], out, minutes=5.0, max_epochs=1)
    maps = list((tmp_path / "v16.pt.work" / "maps").glob("drive-*/poses_tum.txt"))
    assert len(maps) == 1 and result.refiner is None
    assert result.held_out["before"]["model"] == "cnn_t16.pt"
    rec = load_checkpoint(out).meta["adapted"]
    assert rec["n_rings"] == 16 and rec["base"] == "cnn_t16.pt"
    caplog.set_level("INFO")
    head = tmp_path / "head.pt"
    other = adapt([vlp16_log], head, minutes=5.0, max_epochs=1, base=shipped.TRANSLATION,
                  work_dir=tmp_path / "v16.pt.work")  # fmt: skip
    assert any("reusing" in m for m in caplog.messages)  # the mapped labels, not a new map
    assert other.held_out["before"]["model"] == "constant velocity"
    assert load_checkpoint(head).meta["adapted"]["base"] == "cnn_t.pt"
