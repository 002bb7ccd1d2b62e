# SPDX-License-Identifier: MIT
"""Every shipped config and recipe loads, and every recipe chain holds together: a key renamed
in the code, or a step reading a file no step before it writes, would otherwise surface only
when a recipe is rerun, hours into it."""

import re
import shlex
from pathlib import Path

import pytest

from cnnslam.errors import SimulationError
from cnnslam.simulation.dataset import load_config
from cnnslam.training import load_train_config

ROOT = Path(__file__).resolve().parents[1]
KITTI_POSES = ROOT.parent / "shared/data/kitti_odometry/poses"
RECIPES = ROOT / "recipes"
DATASET_CONFIGS = sorted((ROOT / "configs/dataset").glob("*.yaml")) + sorted(
    (RECIPES / "datasets").glob("*.yaml")
)
TRAIN_CONFIGS = sorted((ROOT / "configs/train").glob("*.yaml")) + sorted(
    p for p in RECIPES.glob("*/*.yaml") if p.parent.name != "datasets"
)


@pytest.mark.parametrize("path", DATASET_CONFIGS, ids=lambda p: str(p.relative_to(ROOT)))
def test_dataset_config_loads(path):
    text = path.read_text()
    if "kitti_odometry/poses" in text and not KITTI_POSES.is_dir():
        pytest.skip(f"{KITTI_POSES} absent")
    seqs = load_config(path)["sequences"]
    assert seqs and all(s.get("split", "train") in ("train", "val", "test") for s in seqs)


@pytest.mark.parametrize("path", TRAIN_CONFIGS, ids=lambda p: str(p.relative_to(ROOT)))
def test_train_config_loads(path):
    cfg = load_train_config(path)
    assert cfg.network.kind and cfg.optim.epochs >= 1


def test_a_dataset_config_with_a_misspelt_key_is_rejected(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("chunks:\n  - {prefix: a, seconds: 4.0, count: 2, drive_styel: fast}\n")
    with pytest.raises(SimulationError, match="drive_styel"):
        load_config(bad)


def _commands() -> list[list[str]]:
    """The shell commands of recipes/README.md's code blocks, in order, continuations joined."""
    text = (RECIPES / "README.md").read_text()
    blocks = re.findall(r"```bash\n(.*?)```", text, flags=re.S)
    joined = "\n".join(blocks).replace("\\\n", " ")
    return [shlex.split(line, comments=True) for line in joined.splitlines() if line.strip()]


def test_each_recipe_step_starts_from_a_file_an_earlier_step_writes():
    """Walk recipes/README.md in order: a training step writes OUTPUT_DIR/last.pt and ema.pt, an
    export its output file; every file a step reads from runs/ (init_from, init_cnn_from,
    data.refine_first_pass, an export's input) must be written before it, every set it trains
    on built before it, and the chains must end in the shipped files."""
    written: set[str] = set()
    built: set[str] = set()
    trained: list[Path] = []
    for cmd in _commands():
        if cmd[:2] == ["cnnslam", "dataset"]:
            built.add(cmd[cmd.index("-o") + 1])
        elif cmd[:2] == ["cnnslam", "train"]:
            path = ROOT / cmd[2]
            cfg = load_train_config(path)
            reads = [cfg.init_from, cfg.init_cnn_from, cfg.data.refine_first_pass]
            for f in filter(None, reads):
                assert f in written, f"{cmd[2]} reads {f}, which no earlier step writes"
            for entry in cfg.data.train + cfg.data.val:
                folder = str((Path(cfg.data.root) / entry).parent)
                assert folder in built, f"{cmd[2]} reads {folder}, which no dataset step builds"
            written |= {f"{cfg.output.dir}/last.pt", f"{cfg.output.dir}/ema.pt"}
            trained.append(path)
        elif cmd[:2] == ["python", "tools/export_model.py"]:
            src, dst = cmd[2], cmd[3]
            assert src in written, f"export of {src}, which no earlier step writes"
            written.add(dst)
        else:
            pytest.fail(f"recipes/README.md: unexpected command {cmd}")
    steps = sorted(p for p in TRAIN_CONFIGS if p.is_relative_to(RECIPES))
    assert sorted(trained) == steps  # every recipe config is a step, once
    shipped = ("cnn_t/cnn_t.pt", "cnn_t_refine/cnn_t_refine.pt", "cnn_r/cnn_r.pt")
    shipped += tuple(f"cnn_t{b}/cnn_t{b}.pt" for b in (16, 32, 128))
    shipped += tuple(f"classifiers/{a}_classifier.pt" for a in ("yaw", "roll", "pitch"))
    assert {f"runs/{f}" for f in shipped} <= written


@pytest.mark.parametrize(
    "chain", ["cnn_t", "cnn_t_refine", "cnn_r", "classifiers", "cnn_t16", "cnn_t32", "cnn_t128"]
)
def test_recipe_steps_are_numbered_in_the_order_they_run(chain):
    order = [Path(c[2]) for c in _commands() if c[:2] == ["cnnslam", "train"]]
    own = [p.name for p in order if p.parent.name == chain]
    assert own and own == sorted(own) and all(re.match(r"\d\d_", n) for n in own)
