# SPDX-License-Identifier: MIT
"""Training on synthetic sequences and on (fake) logs: loss goes down, files, resume, caching."""

import csv
import json
from dataclasses import replace

import numpy as np
import pytest
import torch

from cnnslam.errors import ConfigError
from cnnslam.geometry import make_pose, rot_z
from cnnslam.lidar.encoding import Encoder, scaled_world, warp_older
from cnnslam.nn.models import TranslationModel, refine_translations
from cnnslam.training import datasets, load_train_config, train
from cnnslam.types import GroundTruth, Scan

torch.set_num_threads(1)


def _cfg(tmp_path, **over):
    cfg = load_train_config("configs/train/quick.yaml").model_dump()
    cfg["output"]["dir"] = str(tmp_path / "run")
    for section, values in over.items():
        cfg[section].update(values)
    return cfg


def _classifier_cfg(tmp_path, axis, max_deg, n_classes, **over):
    """A tiny classifier on 0.2 deg matrices, one short epoch."""
    net = {"kind": "classifier", "axis": axis, "max_deg": max_deg, "n_classes": n_classes}
    return _cfg(
        tmp_path,
        network={**net, "channels": [4, 8]},
        encoding={"resolution_deg": 0.2},
        optim={"epochs": 1, "batch_size": 2, "max_steps_per_epoch": 2},
        **over,
    )


def test_training_reduces_loss_and_writes_files(tmp_path):
    cfg = _cfg(tmp_path, optim={"epochs": 4, "loss": "mse", "lr": 2e-3})
    s = train(cfg)
    losses = [h["train_loss"] for h in s["history"]]
    assert losses[-1] < 0.7 * losses[0]
    rows = list(csv.DictReader(open(s["csv"])))
    assert [int(r["epoch"]) for r in rows] == [1, 2, 3, 4] and "val_t_err_m" in rows[0]
    model = TranslationModel.load(s["best"])
    t, cov = model.predict(np.zeros((2, 3, 16, 360), np.float32))
    assert t.shape == (3,) and np.all(np.diag(cov) > 0)
    # Same seed, same weights.
    cfg["output"]["dir"] = str(tmp_path / "again")
    assert train(cfg)["weights_sha256"] == s["weights_sha256"]


def test_resume_continues_from_last(tmp_path):
    cfg = _cfg(tmp_path, optim={"epochs": 1})
    train(cfg)
    cfg["optim"]["epochs"] = 2
    cfg["output"]["resume"] = True
    s = train(cfg)
    assert [h["epoch"] for h in s["history"]] == [1, 2]


def test_bad_config_is_a_config_error(tmp_path):
    with pytest.raises(ConfigError, match="optim"):
        load_train_config({"optim": {"epochs": "many"}})
    with pytest.raises(ConfigError, match="not found"):
        train({"data": {"root": str(tmp_path), "train": ["00.mcap"]}, "encoding": {"n_rings": 16}})


class _FakeReader:
    """Stands in for cnnslam.io.registry.open_log: a square world seen while driving."""

    def __init__(self, n=6):
        rng = np.random.default_rng(0)
        self.world = rng.uniform(-30, 30, (5000, 3))
        self.T = np.stack([make_pose(rot_z(0.01 * k), [1.0 * k, 0, 0]) for k in range(n)])
        self.stamps = np.arange(n, dtype=np.int64) * 100_000_000

    def __iter__(self):
        for k, T in enumerate(self.T):
            p = (self.world - T[:3, 3]) @ T[:3, :3]
            ring = np.clip(((p[:, 2] + 30) / 60 * 16).astype(np.int16), 0, 15)
            yield Scan(int(self.stamps[k]), p.astype(np.float32), np.ones(len(p), np.float32), ring)

    def ground_truth(self):
        # GT at half-frame offsets: matched to scan stamps by interpolation.
        mid = (self.stamps[:-1] + self.stamps[1:]) // 2
        return GroundTruth(
            np.r_[self.stamps[0], mid, self.stamps[-1]],
            np.stack(
                [self.T[0]]
                + [make_pose(rot_z(0.01 * (k + 0.5)), [k + 0.5, 0, 0]) for k in range(len(mid))]
                + [self.T[-1]]
            ),
        )


def test_encode_log_caches_and_matches_ground_truth(tmp_path, monkeypatch):
    calls = []
    monkeypatch.setattr(datasets, "_open", lambda p: calls.append(p) or _FakeReader())
    log = tmp_path / "00.mcap"
    log.write_bytes(b"x")
    enc = Encoder(16)
    seq = datasets.encode_log(log, enc, tmp_path / "cache")
    assert seq.images.shape == (6, 3, 16, 360)
    np.testing.assert_allclose(seq.motion[3][:3, 3], [np.cos(0.02), -np.sin(0.02), 0], atol=1e-9)
    again = datasets.encode_log(log, enc, tmp_path / "cache")
    assert len(calls) == 1 and isinstance(again.images, np.memmap)
    np.testing.assert_array_equal(again.images, seq.images)
    assert datasets.log_ring_count(log) == 16
    # The whole trainer on two such logs.
    cfg = _cfg(
        tmp_path,
        data={
            "synthetic": None,
            "root": str(tmp_path),
            "train": ["00.mcap"],
            "val": ["00.mcap"],
            "cache_dir": str(tmp_path / "cache"),
        },
    )
    cfg["optim"]["epochs"] = 1
    s = train(cfg)
    assert s["train_samples"] == 5 and len(calls) == 3  # + ring count; frames from the cache


def test_yaw_augmentation_turns_targets_with_the_columns():
    from cnnslam.geometry import rot_z

    enc = Encoder(16)
    seq = datasets.synthetic_sequence(4, enc, seed=3)
    ds = datasets.PairDataset([seq], 1, "Rt", np.ones(6), augment_yaw_deg=20.0, seed=0)
    plain_x, plain_y = datasets.PairDataset([seq], 1, "Rt", np.ones(6))[2]
    shifts = set()
    for _ in range(8):
        x, y = ds[2]
        # Which column shift was applied, and did the targets turn by the same angle?
        s = next(k for k in range(-20, 21) if np.array_equal(np.roll(plain_x, k, axis=-1), x))
        Rz = rot_z(np.radians(s))
        assert np.allclose(y[:3], Rz @ plain_y[:3].numpy(), atol=1e-5)
        assert np.allclose(y[3:], Rz @ plain_y[3:].numpy(), atol=1e-5)
        shifts.add(s)
    assert len(shifts) > 1 and max(abs(s) for s in shifts) <= 20


def test_mirror_augmentation_reflects_frames_and_motion():
    enc = Encoder(16)
    seq = datasets.synthetic_sequence(6, enc, seed=4)
    plain = datasets.PairDataset([seq], 2, "Rt", np.ones(6))
    mirrored = datasets.PairDataset([seq], 2, "Rt", np.ones(6), seed=0, mirror_prob=0.5)
    kinds = set()
    for _ in range(30):
        (x0, y0), (x, y) = plain[1], mirrored[1]
        if np.array_equal(x.numpy(), x0.numpy()):
            np.testing.assert_array_equal(y.numpy(), y0.numpy())
            kinds.add("plain")
        else:
            np.testing.assert_array_equal(x.numpy(), x0.numpy()[..., ::-1])
            sign = np.array([1, -1, 1, -1, 1, -1], np.float32)
            np.testing.assert_allclose(y.numpy(), y0.numpy() * sign)
            assert not np.allclose(y.numpy(), y0.numpy())  # the drive has lateral motion or yaw
            kinds.add("mirror")
    assert kinds == {"plain", "mirror"}


def test_yaw_classifier_trains_on_fine_matrices(tmp_path):
    cfg = _classifier_cfg(tmp_path, "z", 0.5, 5)
    cfg["data"]["synthetic"]["frames"] = 4
    s = train(cfg)
    assert 0.0 <= s["history"][0]["val_accuracy"] <= 1.0
    from cnnslam.nn.models import ClassifierRotationModel

    assert ClassifierRotationModel.load([s["last"]]).encoder().cols == 1800
    # A classifier with sector pooling starts from this one's convolutions, its scoring fresh.
    from cnnslam.nn.checkpoint import build_network, load_network
    from cnnslam.training.trainer import _init_cnn

    old, ckpt = load_network(s["last"])
    net = build_network({**ckpt.net_config, "sectors": 4})
    _init_cnn(net, s["last"])
    torch.testing.assert_close(net.first.weight, old.first.weight)
    torch.testing.assert_close(net.rest[2].weight, old.rest[2].weight)
    assert net.score[0].in_features == 4 * old.score[0].in_features
    cfg["network"]["n_classes"] = 4  # centres between cones: not column shifts
    with pytest.raises(ConfigError, match="whole cones"):
        train(cfg)


def test_without_validation_logs_best_follows_training_loss(tmp_path):
    cfg = _cfg(tmp_path, optim={"epochs": 1})
    cfg["data"]["synthetic"]["val_sequences"] = 0
    s = train(cfg)
    assert s["val_samples"] == 0 and s["best_score"] == s["history"][0]["train_loss"]
    assert (tmp_path / "run" / "best.pt").is_file()


def _write_encoded(folder, name, seq, enc):
    import json

    folder.mkdir(parents=True, exist_ok=True)
    np.save(folder / f"{name}.images.npy", seq.images)
    np.save(folder / f"{name}.motion.npy", seq.motion)
    (folder / f"{name}.json").write_text(json.dumps({"encoder": enc.settings.to_dict()}))


def test_trainer_reads_encoded_drives_by_pattern_with_cosine_lr(tmp_path):
    enc = Encoder(16)
    for k in range(3):
        seq = datasets.synthetic_sequence(8, enc, seed=k)
        _write_encoded(tmp_path / "enc", f"c-{k:03d}", seq, enc)
    data = {"synthetic": None, "root": str(tmp_path), "train": ["enc/c-00[01].images.npy"],
            "val": ["enc/c-002.images.npy"]}  # fmt: skip
    cfg = _cfg(tmp_path, data=data, optim={"epochs": 2, "lr_schedule": "cosine", "lr": 1e-3})
    s = train(cfg)
    assert s["train_samples"] == 14 and s["val_samples"] == 7 and s["encoder"]["n_rings"] == 16
    ckpt = torch.load(s["last"], weights_only=True)
    lr = ckpt["optimizer"]["param_groups"][0]["lr"]
    assert 1e-5 <= lr < 0.6e-3  # decayed past half-way by the last step
    cfg["data"]["train"] = ["enc/none-*.images.npy"]
    with pytest.raises(ConfigError, match="matches nothing"):
        train(cfg)


def test_batch_norm_statistics_are_re_estimated_under_the_final_weights():
    from cnnslam.nn.checkpoint import build_network
    from cnnslam.training.trainer import recalibrate_batch_norm

    enc = Encoder(16)
    seqs = [datasets.synthetic_sequence(10, enc, seed=k) for k in range(2)]
    net = build_network(
        {"kind": "t", "n_rings": 16, "cols": 360, "channels": [4, 8], "hidden": 8,
         "batch_norm": True}
    )  # fmt: skip
    ds = datasets.PairDataset(seqs, 1, "t", net.output_scale().numpy())
    bn = net.cnn.rest[0]
    net.eval()
    assert float(bn.running_mean.abs().sum()) == 0.0  # fresh: mean 0, var 1
    recalibrate_batch_norm(net, ds, batches=4, batch_size=4)
    assert bn.momentum == 0.1 and not net.training  # settings and mode restored
    x = torch.stack([ds[i][0] for i in range(len(ds))])
    with torch.no_grad():  # the first BN's input: the first layer's pair response
        w = net.cnn.first.weight
        w6 = torch.cat([w[: net.cnn.c1], w[net.cnn.c1 :]], dim=1)
        z = torch.nn.functional.conv2d(x.flatten(1, 2)[:, [3, 4, 5, 0, 1, 2]], w6,
                                       net.cnn.first_bias, padding=1)  # fmt: skip
    # 16 of the 18 pairs seen: the estimate is close to the statistics of all of them.
    np.testing.assert_allclose(bn.running_mean, z.mean(dim=(0, 2, 3)), rtol=0.2, atol=0.02)


def test_cnn_part_initialised_from_another_n_and_wall_budget_ends_training(tmp_path):
    first = train(_cfg(tmp_path, optim={"epochs": 1}))
    cfg = _cfg(tmp_path, optim={"epochs": 50, "max_minutes": 0.0, "lr": 0.0})
    cfg["network"]["n_previous"] = 2
    cfg["init_cnn_from"] = first["last"]
    cfg["output"]["dir"] = str(tmp_path / "n2")
    s = train(cfg)
    assert s["epochs"] == 1  # the budget (none) is spent after the first epoch
    a = torch.load(first["last"], weights_only=True)["state_dict"]
    b = torch.load(s["last"], weights_only=True)["state_dict"]
    assert a["head.2.weight"].shape != b["head.2.weight"].shape  # N = 2: a wider head
    torch.testing.assert_close(a["cnn.first.weight"], b["cnn.first.weight"])  # lr 0: as copied
    cfg["network"]["channels"] = [4, 8, 8]
    cfg["output"]["dir"] = str(tmp_path / "bad")
    with pytest.raises(ConfigError, match="not this network's"):
        train(cfg)


def test_whole_network_initialised_for_fine_tuning_and_other_architectures_rejected(tmp_path):
    first = train(_cfg(tmp_path, optim={"epochs": 1}))
    cfg = _cfg(tmp_path, optim={"epochs": 1, "lr": 0.0, "bn_batches": 0})
    cfg["network"]["dropout"] = 0.0  # holds no weights: still the same network
    cfg["init_from"] = first["last"]
    cfg["output"]["dir"] = str(tmp_path / "tuned")
    s = train(cfg)
    a = torch.load(first["last"], weights_only=True)["state_dict"]
    b = torch.load(s["last"], weights_only=True)["state_dict"]
    for k in ("cnn.first.weight", "head.2.weight"):  # lr 0: every weight as copied
        torch.testing.assert_close(a[k], b[k])
    hidden = cfg["network"]["hidden"]
    cfg["network"]["hidden"] = 2 * hidden
    cfg["output"]["dir"] = str(tmp_path / "bad")
    with pytest.raises(ConfigError, match="init_from"):
        train(cfg)
    cfg["network"]["hidden"] = hidden
    cfg["network"]["fc_rank"] = 2  # a factored head is another architecture
    with pytest.raises(ConfigError, match="init_from"):
        train(cfg)
    cfg["network"]["fc_rank"] = 0
    cfg["network"]["extra_convs"] = 1  # so is a deeper CNN part, until the file is deepened too
    with pytest.raises(ConfigError, match="init_from"):
        train(cfg)
    from cnnslam.nn.checkpoint import load_checkpoint, load_network, save_checkpoint

    net, ckpt = load_network(first["last"])
    save_checkpoint(tmp_path / "deep.pt", net.deepened(1), ckpt.encoder)
    cfg["init_from"] = str(tmp_path / "deep.pt")
    cfg["output"]["dir"] = str(tmp_path / "deep")
    deep = load_checkpoint(train(cfg)["last"])
    assert deep.net_config["extra_convs"] == 1
    new = [k for k in deep.state_dict if k not in a]
    assert new and all(k.startswith("cnn.rest.") for k in new)
    cfg["network"]["extra_convs"] = 0
    # A file written before fc_rank existed: the missing field means the full layer.
    blob = torch.load(first["last"], weights_only=True)
    old = json.loads(blob["net_config"])
    del old["fc_rank"]
    blob["net_config"] = json.dumps(old)
    torch.save(blob, tmp_path / "older.pt")
    cfg["init_from"] = str(tmp_path / "older.pt")
    cfg["output"]["dir"] = str(tmp_path / "from-older")
    assert train(cfg)["epochs"] == 1
    cfg["init_cnn_from"] = first["last"]
    with pytest.raises(ConfigError, match="one of them"):
        train(cfg)


def test_yaw_class_samples_turn_the_current_frame_and_keep_the_label_on_the_match():
    from cnnslam.geometry import make_pose, rot_z
    from cnnslam.nn.classification import ClassifierConfig
    from cnnslam.training.datasets import Sequence, YawClassDataset

    cfg = ClassifierConfig(max_deg=1.5, n_classes=15, cols=1800)
    step = 2 * np.pi / 1800
    rng = np.random.default_rng(3)
    prev = rng.random((3, 4, 1800)).astype(np.float32)
    m = 2  # true yaw: 2 cones; roll(cur, 2) is prev
    motion = np.stack([np.eye(4), make_pose(rot_z(m * step), [1.0, 0.0, 0.0])])
    seq = Sequence("turn", np.stack([prev, np.roll(prev, -m, axis=-1)]), motion)
    plain = YawClassDataset([seq], cfg.angles_rad())
    p, c, label = plain[0]
    assert c.shape[0] == 15 and int(label) == 7 + m
    assert np.array_equal(c[int(label)].numpy(), prev)
    aug = YawClassDataset([seq], cfg.angles_rad(), uniform_classes=True, candidates=6, seed=1)
    labels_seen = set()
    for _ in range(200):
        p, c, label = aug[0]
        assert c.shape[0] == 6
        match = [k for k in range(6) if np.array_equal(c[k].numpy(), p.numpy())]
        assert match == [int(label)]  # the label is the one candidate that undoes the turn
        labels_seen.add(int(label))
    assert len(labels_seen) >= 4  # the label's place among the candidates varies
    full = YawClassDataset([seq], cfg.angles_rad(), uniform_classes=True, seed=2)
    classes = set()
    for _ in range(300):
        p, c, label = full[0]
        assert np.array_equal(c[int(label)].numpy(), p.numpy())
        classes.add(int(label))
    assert len(classes) >= 14  # targets spread over the classes, not only the true 9
    with pytest.raises(ConfigError, match="candidates"):
        YawClassDataset([seq], cfg.angles_rad(), candidates=1)


class _TiltReader:
    """Stands in for open_log: a ground plane and walls seen by a sensor that turns about one
    horizontal axis by `step` a sweep, in place. Each point keeps its laser (ring) throughout."""

    def __init__(self, rot, step, n=4):
        rng = np.random.default_rng(5)
        ground = np.c_[rng.uniform(-25, 25, (6000, 2)), np.full(6000, -1.7)]
        wall = np.c_[rng.uniform(-20, 20, 3000), np.full(3000, 8.0), rng.uniform(-1.7, 3, 3000)]
        self.world = np.r_[ground, wall, wall * [1, -1.5, 1]]
        elev = np.arctan2(self.world[:, 2], np.hypot(self.world[:, 0], self.world[:, 1]))
        self.ring = np.clip((elev + 0.45) / 0.6 * 16, 0, 15).astype(np.int16)
        self.R = [rot(step * k) for k in range(n)]
        self.stamps = np.arange(n, dtype=np.int64) * 100_000_000

    def __iter__(self):
        for k, R in enumerate(self.R):
            p = (self.world @ R).astype(np.float32)  # R^T p: the world in sensor frame k
            yield Scan(int(self.stamps[k]), p, np.ones(len(p), np.float32), self.ring)

    def ground_truth(self):
        return GroundTruth(self.stamps, np.stack([make_pose(R, [0, 0, 0]) for R in self.R]))


def _tilt_log(tmp_path, monkeypatch, rot, step):
    calls = []
    monkeypatch.setattr(datasets, "_open", lambda p: calls.append(p) or _TiltReader(rot, step))
    log = tmp_path / "00.mcap"
    log.write_bytes(b"x")
    return log, calls


def test_clouds_cache_round_trips_the_points_and_motions(tmp_path, monkeypatch):
    from cnnslam.geometry import rot_y

    log, calls = _tilt_log(tmp_path, monkeypatch, rot_y, np.radians(0.4))
    clouds = datasets.load_clouds(log, tmp_path / "cache")
    scans = list(_TiltReader(rot_y, np.radians(0.4)))
    assert len(clouds) == 4
    for f in (0, 3):
        xyz, intensity, ring = clouds.scan(f)
        np.testing.assert_array_equal(xyz, scans[f].xyz)
        np.testing.assert_array_equal(ring, scans[f].ring)
    np.testing.assert_allclose(clouds.motion[2][:3, :3], rot_y(np.radians(0.4)), atol=1e-12)
    again = datasets.load_clouds(log, tmp_path / "cache")
    assert len(calls) == 1 and isinstance(again.xyz, np.memmap)


@pytest.mark.parametrize("axis", ["x", "y"])
def test_tilt_class_samples_reencode_the_turned_points_and_label_the_match(
    tmp_path, monkeypatch, axis
):
    from cnnslam.geometry import rot_x, rot_y
    from cnnslam.nn.classification import ClassifierConfig

    cfg = ClassifierConfig(axis=axis, max_deg=1.3, n_classes=13, n_rings=16)
    a = cfg.angles_rad()
    log, _ = _tilt_log(tmp_path, monkeypatch, {"x": rot_x, "y": rot_y}[axis], a[8])
    clouds = datasets.load_clouds(log, tmp_path / "cache")
    enc = Encoder(16, 0.2)

    def diffs(p, c):
        return np.abs(c.numpy() - p.numpy()[None]).mean(axis=(1, 2, 3))

    p, c, label = datasets.TiltClassDataset([clouds], enc, axis, a)[1]
    assert c.shape == (13, 3, 16, 1800) and int(label) == 8
    # The candidate turned by the true angle is M_{n-1}: the same returns, the same lasers.
    same = np.isclose(c[8].numpy(), p.numpy(), atol=1e-4).mean()
    assert same > 0.999 and np.argmin(diffs(p, c)) == 8 and diffs(p, c)[7] > 1e-3
    aug = datasets.TiltClassDataset([clouds], enc, axis, a, True, candidates=5, seed=1)
    labels = set()
    for _ in range(60):
        p, c, label = aug[2]
        d = diffs(p, c)
        assert c.shape[0] == 5
        # A residual turn of at most half a class: closer than any candidate two classes off.
        far = [k for k in range(5) if abs(k - int(label)) >= 2]
        assert all(d[int(label)] < d[k] for k in far)
        labels.add(int(label))
    assert len(labels) >= 4
    with pytest.raises(ConfigError, match="axis"):
        datasets.TiltClassDataset([clouds], enc, "z", a)


def test_pitch_classifier_trains_from_log_points(tmp_path, monkeypatch):
    from cnnslam.geometry import rot_y
    from cnnslam.nn.models import ClassifierRotationModel

    log, _ = _tilt_log(tmp_path, monkeypatch, rot_y, np.radians(0.4))
    cfg = _classifier_cfg(
        tmp_path,
        "y",
        1.3,
        13,
        data={
            "synthetic": None,
            "root": str(tmp_path),
            "train": ["00.mcap"],
            "val": ["00.mcap"],
            "cache_dir": str(tmp_path / "cache"),
            "classifier_uniform_classes": True,
            "classifier_candidates": 4,
        },
    )
    s = train(cfg)
    assert s["train_samples"] == 3 and 0.0 <= s["history"][0]["val_pitch_err_deg"] < 1.3
    model = ClassifierRotationModel.load([s["last"]])
    scans = list(_TiltReader(rot_y, np.radians(0.4)))
    model.push(scans[0].xyz, scans[0].intensity, scans[0].ring)
    R, cov = model.push(scans[1].xyz, scans[1].intensity, scans[1].ring)
    assert R.shape == (3, 3) and cov[1, 1] > 0
    # Matrices cannot serve: every candidate is re-encoded from the points.
    enc = Encoder(16, 0.2)
    _write_encoded(tmp_path / "enc", "a", datasets.synthetic_sequence(3, enc, seed=1), enc)
    cfg["data"]["train"] = ["enc/a.images.npy"]
    with pytest.raises(ConfigError, match="a.images.npy.*from logs"):
        train(cfg)


def test_intensity_augmentation_scales_or_drops_the_intensity_of_all_frames_alike():
    enc = Encoder(16)
    seq = datasets.synthetic_sequence(5, enc, seed=6)
    x0, y0 = datasets.PairDataset([seq], 2, "t", np.ones(3))[1]
    ds = datasets.PairDataset(
        [seq], 2, "t", np.ones(3), seed=0, intensity_gain=2.0, intensity_drop_prob=0.3
    )
    gains = []
    for _ in range(60):
        x, y = ds[1]
        np.testing.assert_array_equal(x[:, :2].numpy(), x0[:, :2].numpy())  # geometry kept
        np.testing.assert_array_equal(y.numpy(), y0.numpy())  # and the motion
        g = x[:, 2].numpy() / x0[:, 2].numpy()
        assert np.allclose(g, g.flat[0], rtol=1e-5)  # one gain for every frame and cell
        gains.append(float(g.flat[0]))
    gains = np.array(gains)
    dropped = gains == 0
    assert 5 <= dropped.sum() <= 35
    kept = gains[~dropped]
    assert kept.min() >= 0.5 - 1e-6 and kept.max() <= 2.0 + 1e-6
    assert kept.min() < 0.8 and kept.max() > 1.25  # spread over the range, both ways
    with pytest.raises(ConfigError, match="gain"):
        datasets.PairDataset([seq], 2, "t", np.ones(3), intensity_gain=0.5)


def test_world_scale_augmentation_scales_geometry_and_translation_together():
    enc = Encoder(16)
    seq = datasets.synthetic_sequence(5, enc, seed=6)
    x0, y0 = datasets.PairDataset([seq], 2, "Rt", np.ones(6))[1]
    ds = datasets.PairDataset([seq], 2, "Rt", np.ones(6), seed=0, world_scale=1.2)
    factors = []
    for _ in range(40):
        x, y = ds[1]
        s = y[:3].numpy() / y0[:3].numpy()
        assert np.allclose(s, s[0], rtol=1e-4)  # the translation times one factor
        np.testing.assert_array_equal(y[3:].numpy(), y0[3:].numpy())  # the rotation kept
        np.testing.assert_allclose(x.numpy(), scaled_world(x0.numpy(), s[0]), rtol=1e-5, atol=1e-5)
        np.testing.assert_array_equal(x[:, 2].numpy(), x0[:, 2].numpy())  # the intensity kept
        factors.append(float(s[0]))
    assert min(factors) >= 1 / 1.2 - 1e-5 and max(factors) <= 1.2 + 1e-5
    assert min(factors) < 0.95 and max(factors) > 1.05  # spread over the range, both ways
    with pytest.raises(ConfigError, match="world scale"):
        datasets.PairDataset([seq], 2, "t", np.ones(3), world_scale=0.9)


def test_moving_average_of_the_weights_is_written_validated_and_resumed(tmp_path):
    from cnnslam.nn.checkpoint import load_checkpoint

    def params(path):
        sd = load_checkpoint(path).state_dict
        return {k: v for k, v in sd.items() if "running" not in k and "num_batches" not in k}

    # One step: the weights after it are the reference. A decay near 1 keeps the average there
    # (the first update copies the weights), a decay near 0 follows the weights to the end.
    one = _cfg(tmp_path / "one", optim={"epochs": 1, "max_steps_per_epoch": 1, "loss": "mse"})
    train(one)
    first = params(tmp_path / "one" / "run" / "last.pt")
    runs = {}
    slow = 1.0 - 1e-12

    def averaged(name, decay, epochs=1, **over):
        optim = {"epochs": epochs, "max_steps_per_epoch": 4, "loss": "mse", "ema_decay": decay}
        return train(_cfg(tmp_path / name, optim=optim, **over))

    for name, decay in (("slow", slow), ("fast", 1e-12)):
        s = averaged(name, decay)
        assert "ema_val_t_err_m" in s["history"][0] and "val_t_err_m" in s["history"][0]
        meta = load_checkpoint(tmp_path / name / "run" / "ema.pt").meta
        assert meta["ema_decay"] == decay and meta["history"] == s["history"]
        runs[name] = tmp_path / name / "run"
    last = params(runs["slow"] / "last.pt")
    for k, v in params(runs["slow"] / "ema.pt").items():
        torch.testing.assert_close(v, first[k], atol=1e-6, rtol=0)
    assert any(not torch.allclose(last[k], first[k]) for k in first)  # the weights moved on
    for k, v in params(runs["fast"] / "ema.pt").items():
        torch.testing.assert_close(v, params(runs["fast"] / "last.pt")[k], atol=1e-6, rtol=0)
    # Resumed, the average goes on from ema.pt: with the slow decay it stays where it was.
    assert len(averaged("slow", slow, epochs=2, output={"resume": True})["history"]) == 2
    for k, v in params(runs["slow"] / "ema.pt").items():
        torch.testing.assert_close(v, first[k], atol=1e-6, rtol=0)
    with pytest.raises(ConfigError, match="ema_decay"):
        load_train_config({"optim": {"ema_decay": 1.0}})


def test_best_and_ema_best_are_the_epochs_of_lowest_validation_error(tmp_path):
    from cnnslam.nn.checkpoint import load_checkpoint

    def weights(path):
        return {k: v.clone() for k, v in load_checkpoint(path).state_dict.items()}

    run = tmp_path / "run"
    seen = {}  # epoch -> (raw weights, moving average) as written after it
    optim = {"epochs": 5, "max_steps_per_epoch": 3, "loss": "mse", "lr": 5e-3,
             "ema_decay": 0.5, "select": "val_t_err_m"}  # fmt: skip

    def keep(epoch, row):
        seen[epoch + 1] = (weights(run / "last.pt"), weights(run / "ema.pt"))

    s = train(_cfg(tmp_path, optim=optim), callback=keep)
    h = s["history"]
    assert [r["score"] for r in h] == [r["val_t_err_m"] for r in h]
    assert [r["ema_score"] for r in h] == [r["ema_val_t_err_m"] for r in h]
    raw = min(h, key=lambda r: r["val_t_err_m"])["epoch"]
    ema = min(h, key=lambda r: r["ema_val_t_err_m"])["epoch"]
    for name, epoch, k in (("best.pt", raw, 0), ("ema_best.pt", ema, 1)):
        assert load_checkpoint(run / name).meta["epoch"] == epoch
        for key, v in weights(run / name).items():
            torch.testing.assert_close(v, seen[epoch][k][key], atol=0, rtol=0)


def test_strided_sequences_pair_frames_k_apart_with_the_motion_composed():
    from cnnslam.training.trainer import strided

    enc = Encoder(16, 1.0, 3.0, 1.0)
    q = datasets.synthetic_sequence(7, enc, seed=3, name="q")
    one, even, odd = strided([q], [1, 2])
    assert (one.name, even.name, odd.name) == ("q", "q:2+0", "q:2+1")
    np.testing.assert_allclose(one.motion, q.motion, atol=1e-12)
    assert len(even) == 4 and len(odd) == 3
    np.testing.assert_array_equal(odd.images, q.images[[1, 3, 5]])
    np.testing.assert_allclose(even.motion[0], np.eye(4))
    np.testing.assert_allclose(even.motion[2], q.motion[3] @ q.motion[4], atol=1e-12)
    np.testing.assert_allclose(odd.motion[1], q.motion[2] @ q.motion[3], atol=1e-12)
    with pytest.raises(ConfigError, match="strides"):
        strided([q], [0])


def test_distance_weight_counts_a_slow_steps_error_per_metre(tmp_path):
    from cnnslam.training.trainer import _loss, distance_weights

    t = torch.tensor([[0.3, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 2.0, 0.0]])
    np.testing.assert_allclose(distance_weights(t, 0.2), [2.4, 1.0, 1.2 / 2.2], rtol=1e-6)

    class Erring(torch.nn.Module):  # a translation network erring by 0.1 (scaled) everywhere
        def output_scale(self):
            return torch.full((3,), 2.0)  # targets in scaled units: metres times 2

        def forward(self, x):
            return y + 0.1, torch.zeros_like(y)

    x, y = torch.zeros(2, 2, 3, 2, 2), 2.0 * t[:2]  # a 0.3 m and a 1 m step

    def loss(nll, c):
        return float(_loss(Erring(), (x, y), nll, False, "cpu", c))

    # L2: mean of w e^2 = (2.4 + 1) / 2 * 0.01 instead of 0.01; the variance term is the same.
    assert loss(False, 0.2) - loss(False, 0.0) == pytest.approx(0.007, abs=1e-6)
    # NLL at log_var 0: 0.5 e^2 per output, weighted alike.
    assert loss(True, 0.0) == pytest.approx(0.005, abs=1e-6)
    assert loss(True, 0.2) == pytest.approx(0.0085, abs=1e-6)
    s = train(_cfg(tmp_path, optim={"epochs": 1, "loss": "mse", "distance_weight_m": 0.2}))
    assert np.isfinite(s["history"][0]["train_loss"])
    bad = _classifier_cfg(tmp_path, "z", 0.5, 5)
    bad["optim"]["distance_weight_m"] = 0.2
    with pytest.raises(ConfigError, match="translation output"):
        train(bad)


def test_refining_samples_warp_the_older_frames_by_an_erring_estimate():
    enc = Encoder(16)
    seq = datasets.synthetic_sequence(6, enc, seed=7)
    ref = datasets.Refine(enc, np.array([0.05, 0.02, 0.02]), rel=0.05)
    ds = datasets.PairDataset([seq], 2, "t", np.ones(3), seed=3, refine=ref)
    f = 4
    motion = seq.motion[f - 1 : f + 1]
    frames = np.asarray(seq.images[f - 2 : f + 1], dtype=np.float32)
    # No error: the older frames warped by the true motion, nothing left to read.
    d = ds._draw(0, f)
    d["warp"] = np.zeros((2, 3))
    x, y = ds._sample(0, f, d)
    np.testing.assert_array_equal(y.numpy(), np.zeros(3))
    np.testing.assert_allclose(x.numpy(), warp_older(enc, frames, motion), atol=1e-6)
    # An estimate e too far: the motion left is -R^T e, in the current frame's axes.
    e = np.array([[0.0, 0.0, 0.0], [0.10, -0.04, 0.02]])
    d["warp"] = e
    x, y = ds._sample(0, f, d)
    R = motion[-1][:3, :3]
    np.testing.assert_allclose(y.numpy(), -R.T @ e[1], atol=1e-6)
    est = np.array(motion)
    est[1, :3, 3] += e[1]
    np.testing.assert_allclose(x.numpy(), warp_older(enc, frames, est), atol=1e-6)
    # The drawn errors: a share of the step plus noise; validation draws the same every time.
    t = seq.motion[f - 1 : f + 1, :3, 3]
    draws = np.array([ref.draw(np.random.default_rng(k), t) for k in range(2000)])
    want = np.sqrt((0.05 * t) ** 2 + np.array([0.05, 0.02, 0.02]) ** 2)  # (2, 3)
    np.testing.assert_allclose(draws.std(axis=0), want, rtol=0.1)
    # One share of the step for the whole sample: the steps' errors along x go together.
    shared = (0.05**2 * t[0, 0] * t[1, 0]) / (want[0, 0] * want[1, 0])
    assert np.corrcoef(draws[:, 0, 0], draws[:, 1, 0])[0, 1] == pytest.approx(shared, abs=0.06)
    va = datasets.PairDataset([seq], 2, "t", np.ones(3), seed=3, refine=replace(ref, fixed=True))
    np.testing.assert_array_equal(va[1][1].numpy(), va[1][1].numpy())
    assert not np.array_equal(ds[1][1].numpy(), ds[1][1].numpy())
    with pytest.raises(ConfigError, match="translation only"):
        datasets.PairDataset([seq], 2, "Rt", np.ones(6), refine=ref)


def test_training_a_refiner_and_its_config_errors(tmp_path):
    cfg = _cfg(
        tmp_path,
        data={"refine_sigma_m": [0.05, 0.02, 0.02], "refine_rel": 0.05},
        optim={"epochs": 1, "loss": "mse", "max_steps_per_epoch": 2},
    )
    s = train(cfg)
    assert np.isfinite(s["history"][0]["train_loss"]) and np.isfinite(s["history"][0]["val_loss"])
    with pytest.raises(ConfigError, match="need data.refine_sigma_m"):
        train(_cfg(tmp_path, data={"refine_rel": 0.05}))
    with pytest.raises(ConfigError, match="refine_warp need data.refine_sigma_m"):
        train(_cfg(tmp_path, data={"refine_warp": "elevation"}))
    with pytest.raises(ConfigError, match="refine_sigma_m"):
        train(_cfg(tmp_path, data={"refine_sigma_m": [0.05, 0.02]}))


class _ConstantFirstPass:
    """Streams the same translation for every frame after the first, as push() does."""

    def __init__(self, t):
        self.t, self.frames = np.asarray(t), 0

    def reset(self):
        self.frames = 0

    def push(self, image):
        self.frames += 1
        return None if self.frames == 1 else (self.t, np.eye(3))


def test_first_pass_errors_are_added_to_the_refining_draws():
    enc = Encoder(16)
    seq = datasets.synthetic_sequence(6, enc, seed=9)
    c = np.array([1.2, 0.05, -0.02])
    err = datasets.first_pass_errors(_ConstantFirstPass(c), seq)
    np.testing.assert_array_equal(err[0], np.zeros(3))  # the first frame has no step
    np.testing.assert_allclose(err[1:], c - seq.motion[1:, :3, 3], atol=1e-12)
    # No Gaussian draw: the older frames are warped by the first pass's own estimates, and the
    # target is what that pass got wrong on the last step, -R^T e.
    ref = datasets.Refine(enc, np.zeros(3))
    ds = datasets.PairDataset([seq], 2, "t", np.ones(3), seed=3, refine=ref, first_pass=[err])
    f = 4
    x, y = ds[f - 2]
    R = seq.motion[f][:3, :3]
    np.testing.assert_allclose(y.numpy(), -R.T @ err[f], atol=1e-6)
    est = np.array(seq.motion[f - 1 : f + 1])
    est[:, :3, 3] = c
    frames = np.asarray(seq.images[f - 2 : f + 1], dtype=np.float32)
    np.testing.assert_allclose(x.numpy(), warp_older(enc, frames, est), atol=1e-6)
    for bad in ({"refine": None}, {"first_pass": [err[:-1]]}):
        kw = {"refine": ref, "first_pass": [err], **bad}
        with pytest.raises(ConfigError, match="first-pass errors"):
            datasets.PairDataset([seq], 2, "t", np.ones(3), **kw)


def test_training_a_refiner_on_a_first_pass_and_its_config_errors(tmp_path):
    first = train(_cfg(tmp_path, optim={"epochs": 1, "max_steps_per_epoch": 2}))["last"]
    cfg = _cfg(
        tmp_path / "r",
        data={"refine_sigma_m": [0.02] * 3, "refine_first_pass": first, "refine_warp": "elevation"},
        optim={"epochs": 1, "loss": "mse", "max_steps_per_epoch": 2},
    )
    s = train(cfg)
    assert np.isfinite(s["history"][0]["train_loss"]) and np.isfinite(s["history"][0]["val_loss"])
    # The warp it was trained on travels in the checkpoint, for refine_translations.
    assert TranslationModel.load(s["last"]).warp_by_elevation
    assert not TranslationModel.load(first).warp_by_elevation
    with pytest.raises(ConfigError, match="refine_first_pass needs data.refine_sigma_m"):
        train(_cfg(tmp_path / "r", data={"refine_first_pass": first}))
    shipped = "cnnslam/weights/cnn_t.pt"  # 64 rings, the quick worlds 16
    with pytest.raises(ConfigError, match="refine_first_pass .*cnn_t.pt: it encodes"):
        train(
            _cfg(tmp_path / "r", data={"refine_sigma_m": [0.02] * 3, "refine_first_pass": shipped})
        )


class _ConstantRefiner:
    """Reads the same motion left from any frames, and records what it was shown."""

    n_previous = 2
    warp_by_elevation = False

    def __init__(self, enc, u):
        self.enc, self.u, self.seen = enc, np.asarray(u), []

    def encoder(self):
        return self.enc

    def predict(self, frames):
        self.seen.append(frames)
        return self.u, np.eye(3)


def test_refined_translations_add_the_motion_left_in_time_order():
    enc = Encoder(16)
    seq = datasets.synthetic_sequence(6, enc, seed=8)
    est = np.array(seq.motion)
    est[:, :3, :3] = rot_z(0.02)  # each step turns, so R u differs from u
    u = np.array([0.03, -0.01, 0.0])
    ref = _ConstantRefiner(enc, u)
    out = refine_translations(ref, seq.images, est, iterations=2)
    np.testing.assert_array_equal(out[:2], est[:2])  # fewer than N previous frames: kept
    np.testing.assert_allclose(out[2:, :3, 3], est[2:, :3, 3] + 2 * (rot_z(0.02) @ u), atol=1e-12)
    np.testing.assert_array_equal(out[:, :3, :3], est[:, :3, :3])
    assert len(ref.seen) == 2 * (len(est) - 2)
    # The last frame's second pass sees the older frames warped by the refined estimates.
    frames = np.asarray(seq.images[-3:], dtype=np.float32)
    once = out[-2:].copy()
    once[1, :3, 3] -= rot_z(0.02) @ u
    np.testing.assert_allclose(ref.seen[-1], warp_older(enc, frames, once), atol=1e-6)
    # A refiner trained on warps by elevation is shown warps by elevation.
    ref.warp_by_elevation, ref.seen = True, []
    out = refine_translations(ref, seq.images, est)
    first = np.asarray(seq.images[:3], dtype=np.float32)
    np.testing.assert_allclose(ref.seen[0], warp_older(enc, first, est[1:3], True), atol=1e-6)
    assert not np.allclose(ref.seen[0], warp_older(enc, first, est[1:3]), atol=1e-3)


def test_batch_norm_statistics_from_a_set_smaller_than_one_batch():
    # 9 samples, batches of 16: one short batch, not none (which would leave mean 0, var 1).
    from cnnslam.nn.checkpoint import build_network
    from cnnslam.training.trainer import recalibrate_batch_norm

    enc = Encoder(16)
    net = build_network(
        {"kind": "t", "n_rings": 16, "cols": 360, "channels": [4, 8], "hidden": 8,
         "batch_norm": True}
    )  # fmt: skip
    ds = datasets.PairDataset([datasets.synthetic_sequence(10, enc, seed=0)], 1, "t",
                              net.output_scale().numpy())  # fmt: skip
    assert len(ds) == 9
    recalibrate_batch_norm(net, ds, batches=20, batch_size=16)
    assert float(net.cnn.rest[0].running_mean.abs().sum()) > 0.0
