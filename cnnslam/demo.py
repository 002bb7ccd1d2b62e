# SPDX-License-Identifier: MIT
"""The demo: a short simulated drive mapped with the shipped models and the default config.

The log is simulated into the results folder and reused by the next demo only when it was made
with the same settings (recorded in demo.settings.json beside it, written after the log is
complete); otherwise it is simulated again.
"""

from __future__ import annotations

import json
import logging
from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path

from cnnslam.errors import InputError
from cnnslam.io.atomic import atomic_write

log = logging.getLogger(__name__)

LOG_NAME = "demo.mcap"
SETTINGS_NAME = "demo.settings.json"

Progress = Callable[[int, int], None]


@dataclass(frozen=True)
class DemoSettings:
    """What the demo's log is simulated from; a change in any of them simulates it again."""

    seconds: float = 12.0  # length of the drive
    seed: int = 7
    world: str = "urban"
    sensor: str = "hdl64e"
    imu_grade: str = "oxts-rt3003"


def _recorded(out_dir: Path) -> DemoSettings | None:
    """The settings the log in out_dir was simulated with, None when unknown or unreadable."""
    path = out_dir / SETTINGS_NAME
    if not (out_dir / LOG_NAME).is_file() or not path.is_file():
        return None
    try:
        return DemoSettings(**json.loads(path.read_text()))
    except (ValueError, TypeError):  # not JSON, or other fields: an older or foreign file
        return None


def demo_log(
    out_dir: str | Path, settings: DemoSettings = DemoSettings(), progress: Progress | None = None
) -> tuple[Path, bool]:
    """The demo's log in out_dir, simulated unless one with these settings is there already;
    returns (log path, whether it was simulated now)."""
    from cnnslam.simulation import simulate_log  # only when a demo runs: the simulator is big

    out_dir = Path(out_dir)
    if out_dir.exists() and not out_dir.is_dir():
        raise InputError(f"{out_dir}: expected a results folder, found a file")
    log_path = out_dir / LOG_NAME
    if _recorded(out_dir) == settings:
        log.info("reusing %s (simulated with the same settings)", log_path)
        return log_path, False
    out_dir.mkdir(parents=True, exist_ok=True)
    # The old record goes first: a simulation cut short must not leave a log that looks reusable.
    (out_dir / SETTINGS_NAME).unlink(missing_ok=True)
    simulate_log(
        log_path,
        world=settings.world,
        sensor=settings.sensor,
        imu_grade=settings.imu_grade,
        seconds=settings.seconds,
        seed=settings.seed,
        progress=progress,
    )
    with atomic_write(out_dir / SETTINGS_NAME) as f:
        json.dump(asdict(settings), f, indent=2)
        f.write("\n")
    return log_path, True


def run_demo(
    out_dir: str | Path,
    seconds: float = DemoSettings.seconds,
    simulate_progress: Progress | None = None,
    map_progress: Progress | None = None,
):
    """Simulate a short urban drive with the HDL-64E (when needed) and map it with the shipped
    models; returns the mapping run's MapSummary."""
    from cnnslam.config import Config
    from cnnslam.pipeline import Mapper

    log_path, _ = demo_log(out_dir, DemoSettings(seconds=seconds), progress=simulate_progress)
    return Mapper(Config(), log_path, out_dir, progress=map_progress).run()
