# SPDX-License-Identifier: MIT
"""tools/eval_encoded.py: the sweep error and path ratio of a model over encoded drive sets."""

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tools"))

from eval_encoded import drives, score_set  # noqa: E402

from cnnslam.lidar.encoding import Encoder  # noqa: E402
from cnnslam.training.datasets import save_encoded  # noqa: E402

_ENCODER = Encoder(2, resolution_deg=45.0)  # [3, 2, 8] matrices


class _Constant:
    """A CNN-t that reads every sweep as 0.5 m forward (None for a drive's first frame)."""

    def __init__(self, encoder=_ENCODER):
        self._encoder = encoder

    def encoder(self):
        return self._encoder

    def reset(self):
        self.first = True

    def push(self, image):
        first, self.first = self.first, False
        return None if first else (np.array([0.5, 0.0, 0.0]), np.eye(3))


def _drive(folder: Path, name: str, step_m: float, frames: int = 4) -> None:
    folder.mkdir(exist_ok=True)
    motion = np.tile(np.eye(4), (frames, 1, 1))
    motion[1:, 0, 3] = step_m  # row f: frame f in frame f - 1
    images = np.zeros((frames, *_ENCODER.shape), np.float32)
    save_encoded(folder / name, images, motion, {"encoder": _ENCODER.settings.to_dict()})


def test_scores_each_set_against_its_motion_files(tmp_path):
    _drive(tmp_path / "a", "d0", 0.5)
    _drive(tmp_path / "a", "d1", 0.5)
    _drive(tmp_path / "b", "d0", 0.6)
    exact = score_set(_Constant(), drives(tmp_path / "a", 10))
    assert exact["drives"] == 2 and exact["sweeps"] == 6
    assert exact["frame_err_m"] == pytest.approx(0.0) and exact["path_ratio"] == pytest.approx(1.0)
    short = score_set(_Constant(), drives(tmp_path / "b", 10))
    assert short["frame_err_m"] == pytest.approx(0.1)
    assert short["path_ratio"] == pytest.approx(0.5 / 0.6)


def test_picks_drives_evenly_and_rejects_what_is_not_a_set(tmp_path):
    for k in range(5):
        _drive(tmp_path / "s", f"d{k}", 0.5)
    assert [p.name for p in drives(tmp_path / "s", 3)] == [
        "d0.images.npy", "d2.images.npy", "d4.images.npy",
    ]  # fmt: skip
    with pytest.raises(SystemExit, match="no .*images.npy drives"):
        drives(tmp_path / "empty", 3)
    with pytest.raises(SystemExit, match="d0.images.npy: encoded with .* the training encoder"):
        score_set(_Constant(Encoder(2)), drives(tmp_path / "s", 5))  # 360 columns, not 8
    np.save(tmp_path / "s" / "d1.motion.npy", np.tile(np.eye(4), (3, 1, 1)))
    with pytest.raises(
        SystemExit, match=r"d1.images.npy: images \(4, 3, 2, 8\) and motions \(3, 4, 4\)"
    ):
        score_set(_Constant(), drives(tmp_path / "s", 5))
    (tmp_path / "s" / "d1.motion.npy").unlink()
    with pytest.raises(SystemExit, match="d1.images.npy: .*d1.motion.npy"):
        score_set(_Constant(), drives(tmp_path / "s", 5))
