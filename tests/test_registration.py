# SPDX-License-Identifier: MIT
"""Scan-to-map registration with known answers: a moved scene is found again, implausible
results are rejected, and a corridor's blind axis is left to the CNN in fuse() and the graph."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import StepCnn

from cnnslam.geometry import inv_pose, make_pose, rotation_angle, so3_exp
from cnnslam.graph import PoseGraph
from cnnslam.odometry import fuse
from cnnslam.registration import (
    SIZE_HISTORY,
    Registration,
    RegistrationProcess,
    weak_directions,
    without_weak_directions,
)
from cnnslam.worker import ProcessWorker, WorkerError

CNN_X_M = 0.7  # the CNN's step along the corridor
CNN_SIGMA_M = 0.02  # 2 cm, a confident CNN-t
IMU_SIGMA_RAD = np.radians(0.1)
# Where the scenes sit in the map: off the voxel grid, so walls never lie on voxel boundaries
# (a wall exactly on one finds half of its voxels empty in VGICP's one-voxel lookup).
PLACEMENT = make_pose(so3_exp([0.0, 0.0, 0.3]), [0.37, 0.41, 0.13])


def _plane(origin, u, v, lu: float, lv: float, step: float = 0.2) -> np.ndarray:
    a, b = np.meshgrid(np.arange(0.0, lu, step), np.arange(0.0, lv, step), indexing="ij")
    return np.asarray(origin) + a.reshape(-1, 1) * np.asarray(u) + b.reshape(-1, 1) * np.asarray(v)


def _box(lo, hi, step: float = 0.2) -> np.ndarray:
    lo, d = np.asarray(lo, float), np.asarray(hi, float) - np.asarray(lo, float)
    ex, ey, ez = np.eye(3)
    return np.concatenate(
        [
            _plane(lo, ey, ez, d[1], d[2], step),
            _plane(lo + ex * d[0], ey, ez, d[1], d[2], step),
            _plane(lo, ex, ez, d[0], d[2], step),
            _plane(lo + ey * d[1], ex, ez, d[0], d[2], step),
            _plane(lo + ez * d[2], ex, ey, d[0], d[1], step),
        ]
    )


def _pole(x: float, y: float, radius: float = 0.2, height: float = 5.0) -> np.ndarray:
    a, z = np.meshgrid(np.linspace(0, 2 * np.pi, 16, endpoint=False), np.arange(0, height, 0.1))
    return np.stack([x + radius * np.cos(a).ravel(), y + radius * np.sin(a).ravel(), z.ravel()], 1)


def _place(P: np.ndarray, T: np.ndarray) -> np.ndarray:
    return P @ T[:3, :3].T + T[:3, 3]


def _street() -> np.ndarray:
    """Ground, buildings and poles around the sensor (1.7 m above the ground): every direction
    of the pose is fixed by the geometry. ~70k points."""
    ground = _plane([-20, -20, 0], [1, 0, 0], [0, 1, 0], 40, 40, 0.25)
    boxes = [
        ([5, 6, 0], [15, 10, 5]),
        ([-12, -14, 0], [-4, -8, 7]),
        ([9, -12, 0], [14, -6, 4]),
        ([-18, 5, 0], [-13, 12, 6]),
        ([-3, 10, 0], [3, 14, 4]),
    ]
    poles = [(3, -4), (8, 3), (-6, 4), (-3, -5), (17, 0), (0, -12)]
    parts = [ground] + [_box(lo, hi) for lo, hi in boxes] + [_pole(x, y) for x, y in poles]
    return _place(np.concatenate(parts) - [0, 0, 1.7], PLACEMENT)


def _corridor() -> np.ndarray:
    """Two parallel walls 6.2 m apart, floor and ceiling, 80 m along x and nothing along it:
    translation along x is unobservable."""
    ex, ey, ez = np.eye(3)
    x0, length = -40.13, 80.0
    return np.concatenate(
        [
            _plane([x0, -3.07, -1.53], ex, ez, length, 3.8),
            _plane([x0, 3.11, -1.53], ex, ez, length, 3.8),
            _plane([x0, -3.07, -1.53], ex, ey, length, 6.18),
            _plane([x0, -3.07, 2.27], ex, ey, length, 6.18),
        ]
    )


def _seen_from(P: np.ndarray, T: np.ndarray) -> np.ndarray:
    """The map points P as a sensor at pose T sees them."""
    return _place(P, inv_pose(T))


def _mapped(P: np.ndarray, **kwargs) -> Registration:
    """A Registration whose local map is the scene P, inserted at the identity."""
    reg = Registration(**kwargs)
    assert reg.register(P, np.eye(4)) is None and reg.last_rejection is None  # empty map
    reg.update(np.eye(4))
    return reg


def _errors(T: np.ndarray, truth: np.ndarray) -> tuple[float, float]:
    E = inv_pose(truth) @ T
    return float(np.linalg.norm(E[:3, 3])), float(np.degrees(rotation_angle(E[:3, :3])))


# Known transform: 0.8 m forward, 0.3 m left, 2 deg yaw; the guess 0.2 m and 1 deg off it.
TRUTH = make_pose(so3_exp([0.0, 0.0, np.radians(2.0)]), [0.8, 0.3, 0.0])
GUESS = TRUTH @ make_pose(so3_exp([0.0, 0.0, np.radians(1.0)]), [0.15, -0.13, 0.02])


@pytest.fixture(scope="module")
def street() -> np.ndarray:
    return _street()


def test_moved_scene_is_found_again(street):
    assert _errors(GUESS, TRUTH)[0] > 0.19 and _errors(GUESS, TRUTH)[1] > 0.99
    reg = _mapped(street)
    result = reg.register(_seen_from(street, TRUTH), GUESS)
    assert result is not None, reg.last_rejection
    dt, dr = _errors(result.T, TRUTH)
    assert dt < 0.01 and dr < 0.05, (dt, dr)
    assert result.inliers > 0.9 and result.degenerate == 0
    assert result.information.shape == (6, 6)
    np.testing.assert_allclose(result.information, result.information.T)
    assert np.all(np.linalg.eigvalsh(result.information) > 0)
    # update() adds the scan at its pose: the map now holds both, and the same scan still fits.
    reg.update(result.T)
    again = reg.register(_seen_from(street, TRUTH), result.T)
    assert again is not None and _errors(again.T, TRUTH)[0] < 0.01


def test_result_far_from_the_prediction_is_rejected(street):
    scan = _seen_from(street, TRUTH)
    # The registration converges to the truth, 0.2 m from the guess: beyond a 0.1 m jump.
    reg = _mapped(street, max_jump_m=0.1)
    assert reg.register(scan, GUESS) is None
    assert reg.last_rejection == "far from the prediction (translation)"
    # The same for rotation: the guess's translation exact, its yaw 1 deg off; 0.5 deg allowed.
    reg = _mapped(street, max_jump_deg=0.5)
    guess = TRUTH @ make_pose(so3_exp([0.0, 0.0, np.radians(1.0)]))
    assert reg.register(scan, guess) is None
    assert reg.last_rejection == "far from the prediction (rotation)"
    # A later accepted registration clears the reason.
    assert reg.register(scan, TRUTH) is not None and reg.last_rejection is None


def test_scan_that_does_not_overlap_the_map_is_rejected(street):
    reg = _mapped(street)
    scan = _seen_from(street, TRUTH)
    # Placed 300 m away (a wrong guess, or a map left behind): no point finds the map.
    assert reg.register(scan, TRUTH @ make_pose(t=[300.0, 0.0, 0.0])) is None
    assert reg.last_rejection == "few points matched the local map"
    # Half of the street only: fewer points than min_inlier_fraction find the map.
    reg = _mapped(street[street[:, 0] > PLACEMENT[0, 3]], min_inlier_fraction=0.7)
    assert reg.register(scan, GUESS) is None
    assert reg.last_rejection == "few points matched the local map"


def test_a_blinded_scan_is_rejected_but_a_lasting_sparse_scene_is_not(street):
    scan = _seen_from(street, TRUTH)
    reg = _mapped(street)
    for _ in range(3):
        assert reg.register(scan, GUESS) is not None
    # A truck alongside: one sweep sees only a pole and a wall nearby (~3 % of the points).
    near = street[np.linalg.norm(street[:, :2] - [8.4, 3.4], axis=1) < 4.0]
    blinded = _seen_from(near, TRUTH)
    assert reg.register(blinded, GUESS) is None
    assert reg.last_rejection.startswith("few points in the scan (")
    # Kept sparse, it becomes the usual scene within about half the history: registered again.
    results = [reg.register(blinded, TRUTH) for _ in range(SIZE_HISTORY)]
    assert results[-1] is not None, reg.last_rejection
    assert sum(r is None for r in results) <= SIZE_HISTORY // 2 + 1
    # The same sweep with the share check off is fitted (the guard, not the fit, refused it).
    reg = _mapped(street, min_point_share=0.0)
    reg.register(scan, GUESS)
    assert reg.register(blinded, TRUTH) is not None


# -- a corridor: registration is blind along its axis ----------------------------------------

CORRIDOR_TRUTH = make_pose(so3_exp([0.0, 0.0, np.radians(0.5)]), [CNN_X_M, 0.05, 0.02])
# The registration starts 0.4 m ahead of the truth along the axis (constant velocity, say).
CORRIDOR_GUESS = make_pose(t=[1.1, 0.0, 0.0])
PREDICTION = make_pose(so3_exp([0.0, 0.0, np.radians(0.5)]), [CNN_X_M, 0.0, 0.0])


@pytest.fixture(scope="module")
def corridor_result():
    P = _corridor()
    reg = _mapped(P)
    result = reg.register(_seen_from(P, CORRIDOR_TRUTH), CORRIDOR_GUESS)
    assert result is not None, reg.last_rejection
    return result


def _info_along(information: np.ndarray, direction: np.ndarray) -> float:
    d = np.asarray(direction, float) / np.linalg.norm(direction)
    return float(d @ information[3:, 3:] @ d)


def test_corridor_registration_reports_its_blind_axis(corridor_result):
    r = corridor_result
    assert r.degenerate >= 1 and r.inliers > 0.9
    # y, z and the rotation are fixed by the walls, floor and ceiling
    assert abs(r.T[1, 3] - 0.05) < 0.005 and abs(r.T[2, 3] - 0.02) < 0.005
    assert np.degrees(rotation_angle(inv_pose(CORRIDOR_TRUTH)[:3, :3] @ r.T[:3, :3])) < 0.05
    # The information is in the scan's frame (right perturbation): the axis there is R^T e_x.
    R = r.T[:3, :3]
    axis, side, up = (R.T @ e for e in np.eye(3))
    along = _info_along(r.information, axis)
    across = min(_info_along(r.information, side), _info_along(r.information, up))
    # Negligible: a sigma along the axis at least 100 times the sigma across it.
    assert along < 1e-4 * across, (along, across)
    # ... and far below what a 2 cm CNN step carries, so that the CNN holds the axis.
    assert along < 0.01 / CNN_SIGMA_M**2, along


def test_fuse_takes_the_cnn_along_the_corridor_and_the_registration_across(corridor_result):
    r = corridor_result
    assert abs(r.T[0, 3] - CNN_X_M) > 0.05  # the registration's x is elsewhere
    fused = fuse(
        r.T, r.information, PREDICTION, np.eye(3) * IMU_SIGMA_RAD**2, np.eye(3) * CNN_SIGMA_M**2
    )
    assert abs(fused[0, 3] - CNN_X_M) < 0.001, fused[:3, 3]
    np.testing.assert_allclose(fused[1:3, 3], r.T[1:3, 3], atol=0.001)
    np.testing.assert_allclose(fused[:3, :3] @ fused[:3, :3].T, np.eye(3), atol=1e-9)


def test_pose_graph_takes_the_cnn_along_the_corridor(corridor_result):
    r = corridor_result
    g = PoseGraph()
    g.add_pose(0, np.eye(4))
    g.add_pose(1, r.T)  # the registration as the initial guess: its x is 0.3 m off
    g.add_translation(0, 1, PREDICTION[:3, 3], np.eye(3) * CNN_SIGMA_M**2)
    g.add_rotation(0, 1, PREDICTION[:3, :3], np.eye(3) * IMU_SIGMA_RAD**2)
    g.add_relative(0, 1, r.T, r.information)
    g.optimize()
    X = g.poses()[1]
    assert abs(X[0, 3] - CNN_X_M) < 0.002, X[:3, 3]
    np.testing.assert_allclose(X[1:3, 3], r.T[1:3, 3], atol=0.002)


# -- without_weak_directions ----------------------------------------------------------------


def _information(trans_eigs, rot_eigs=(2.3e6, 3.9e8, 7.1e8), seed=0):
    """A 6x6 information with the given translation eigenvalues along random axes V and
    rotation-translation coupling only through the strong axes. The defaults are the size of
    the corridor's: the rotation's lever arm makes its block hundreds of times the translation's."""
    rng = np.random.default_rng(seed)
    V, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    H = np.zeros((6, 6))
    H[:3, :3] = np.diag(rot_eigs)
    H[3:, 3:] = V @ np.diag(trans_eigs) @ V.T
    strong = V[:, 1:] @ V[:, 1:].T  # V's first axis is the weakest
    H[:3, 3:] = rng.normal(size=(3, 3)) @ strong * 1e4
    H[3:, :3] = H[:3, 3:].T
    assert np.all(np.linalg.eigvalsh(H) > 0)
    return H, V


def test_weak_translation_direction_is_removed():
    H, V = _information([3.3e3, 7.7e5, 1.3e6])  # 0.0043 of the largest: weak at ratio 0.02
    out, count = without_weak_directions(H, 0.02)
    assert count == 1
    np.testing.assert_allclose(out, out.T)
    assert np.all(np.linalg.eigvalsh(out) > 0)  # still a valid noise model
    weak, kept = V[:, 0], V[:, 1:]
    # Gone: its sigma at least 100 times the weakest kept direction's
    assert _info_along(out, weak) < 1e-4 * 7.7e5, _info_along(out, weak)
    # The rest as it was: the strong axes, the rotation block and their coupling
    np.testing.assert_allclose(
        kept.T @ out[3:, 3:] @ kept, kept.T @ H[3:, 3:] @ kept, rtol=1e-3, atol=1.0
    )
    np.testing.assert_allclose(np.diag(out[:3, :3]), np.diag(H[:3, :3]), rtol=1e-3)
    np.testing.assert_allclose(out[:3, 3:] @ kept, H[:3, 3:] @ kept, rtol=1e-6)


def test_well_conditioned_information_is_unchanged():
    H, _ = _information([2.0e5, 7.7e5, 1.3e6])  # 0.15 of the largest, as in a street
    out, count = without_weak_directions(H, 0.02)
    assert count == 0
    np.testing.assert_array_equal(out, H)


def test_weak_directions_are_those_no_surface_faces():
    rng = np.random.default_rng(0)
    # A tunnel: walls face y, floor and ceiling face z, the normals' noise a degree.
    n = np.concatenate([np.tile([0.0, 1.0, 0.0], (400, 1)), np.tile([0.0, 0.0, 1.0], (600, 1))])
    n += rng.normal(0, np.radians(1.0), n.shape)
    weak = weak_directions(n, 0.01)
    assert weak.shape == (3, 1)
    assert abs(abs(weak[0, 0]) - 1.0) < 1e-3  # the axis, x
    # One surface in twenty across the axis (posts, a facade's recesses): not degenerate.
    across = np.tile([1.0, 0.0, 0.0], (50, 1))
    assert weak_directions(np.concatenate([n, across]), 0.01).shape == (3, 0)


def test_prepare_tells_the_blind_axis_before_aligning():
    """prepare() counts the open directions from the scan alone (the CNN is asked before the
    alignment), and align() after it gives what register() gives."""
    P = _corridor()
    reg = _mapped(P)
    scan = _seen_from(P, CORRIDOR_TRUTH)
    assert reg.prepare(scan) == 1
    prepared = reg.align(CORRIDOR_GUESS)
    both = _mapped(P).register(scan, CORRIDOR_GUESS)
    np.testing.assert_allclose(prepared.T, both.T, atol=1e-4)
    assert prepared.weak.shape == (3, 1) and abs(prepared.weak[0, 0]) > 0.99  # the x axis
    street = _street()
    reg = _mapped(street)
    assert reg.prepare(_seen_from(street, TRUTH)) == 0


def test_a_blinded_scan_keeps_constant_velocity_and_the_cnn_is_not_read(street):
    from cnnslam.odometry import Odometry, RotationSource
    from cnnslam.types import Scan

    near = street[np.linalg.norm(street[:, :2] - [8.4, 3.4], axis=1) < 4.0]
    truths = [make_pose(t=[0.5 * k, 0.0, 0.0]) for k in range(7)]
    warnings: list = []
    cnn = StepCnn()  # 1 m a step where the truth is 0.5 m: read, it would show
    odo = Odometry(
        PoseGraph(),
        cnn,
        RotationSource(warn=warnings.append),
        registration=Registration(),
        warn=warnings.append,
    )
    for k, T in enumerate(truths):
        xyz = _seen_from(near if k == 4 else street, T).astype(np.float32)
        ring = np.zeros(len(xyz), np.int64)
        step = odo.step(Scan(k * 100_000_000, xyz, np.zeros(len(xyz), np.float32), ring=ring))
        assert _errors(step.pose, T)[0] < 0.02, (k, step.pose[:3, 3])
    assert cnn.pushed == 0 and odo.cnn_steps == 0
    assert odo.registered == 5  # all but the first and the blinded one
    assert any("few points in the scan" in w for w in warnings)


def _swept(street: np.ndarray, x0: float, v_m_s: float) -> tuple[np.ndarray, np.ndarray]:
    """The street as a sensor moving along x at v_m_s sees it during the 0.1 s sweep that ends
    at x0: each point measured at its azimuth's time (seconds before the stamp, <= 0)."""
    xyz = _place(street, inv_pose(PLACEMENT))  # the street around the sensor's start
    t = -0.1 + 0.1 * (np.arctan2(xyz[:, 1], xyz[:, 0]) + np.pi) / (2 * np.pi)
    xyz[:, 0] -= x0 + v_m_s * t
    return xyz, t


def test_a_log_that_starts_moving_has_its_first_scans_put_back_straight(street):
    from cnnslam.odometry import Odometry, RotationSource
    from cnnslam.types import Scan

    def run(straighten: bool) -> list[float]:
        """The error of each step's length (the truth: 0.6 m a sweep from the start)."""
        odo = Odometry(PoseGraph(), None, RotationSource(), registration=Registration())
        errors = []
        for k in range(5):
            xyz, t = _swept(street, 0.6 * k, 6.0)
            n = len(xyz)
            scan = Scan(k * 100_000_000, xyz.astype(np.float32), np.zeros(n, np.float32),
                        ring=np.zeros(n, np.int64), point_time=t.astype(np.float32))  # fmt: skip
            step = odo.step(scan)
            if k == 0 and not straighten:
                odo._first_points = None  # the first two scans stay in the map as measured
            if k:
                errors.append(abs(np.linalg.norm(step.motion[:3, 3]) - 0.6))
        return errors

    straight, skewed = run(True), run(False)
    assert max(straight) < 0.01, straight
    # Step 2, the first against the map of scans 0 and 1: 2.7 cm off with them skewed
    assert skewed[1] > 0.02 and skewed[1] > 5 * straight[1], (straight, skewed)


# -- the registration in a worker process ------------------------------------------------------


def test_registration_process_answers_as_the_registration_itself(street):
    """The mapper's RegistrationProcess: the same results, rejections and sparse verdicts as a
    Registration in this process, update() and restart() included."""
    scan, far = _seen_from(street, TRUTH), TRUTH @ make_pose(t=[300.0, 0.0, 0.0])
    near = _seen_from(street[np.linalg.norm(street[:, :2] - [8.4, 3.4], axis=1) < 4.0], TRUTH)
    inline, remote = Registration(), RegistrationProcess()
    try:
        for reg in (inline, remote):
            assert reg.register(street, np.eye(4)) is None and reg.last_rejection is None
            reg.update(np.eye(4))
        for xyz, guess in ((scan, GUESS), (scan, far), (near, GUESS), (scan, TRUTH)):
            a, b = inline.register(xyz, guess), remote.register(xyz, guess)
            assert (a is None) == (b is None)
            assert (inline.last_rejection, inline.sparse) == (remote.last_rejection, remote.sparse)
            if a is not None:
                np.testing.assert_allclose(b.T, a.T, atol=1e-5)  # OpenMP sums: any order
                scale = np.abs(a.information).max()
                np.testing.assert_allclose(b.information, a.information, atol=1e-4 * scale)
                inline.update(a.T)
                remote.update(b.T)
        assert remote.last_rejection is None and _errors(b.T, TRUTH)[0] < 0.01
        for reg in (inline, remote):
            reg.restart(street, scan)  # the map again: the street, then the scan at TRUTH
            reg.update(TRUTH)
        a, b = inline.register(scan, GUESS), remote.register(scan, GUESS)
        np.testing.assert_allclose(b.T, a.T, atol=1e-5)  # OpenMP sums: any order
        for reg in (inline, remote):  # prepared ahead, behind the update: the same answers
            reg.update(TRUTH)
            reg.post_prepare(near)
        assert inline.prepared() == remote.prepared() and inline.sparse == remote.sparse
        assert remote.sparse  # the few points of `near` against the scans before
        a, b = inline.align(GUESS), remote.align(GUESS)
        assert a is None and b is None and inline.last_rejection == remote.last_rejection
    finally:
        remote.close()
    with pytest.raises(WorkerError, match="registration process was closed"):
        remote.update(np.eye(4))


def test_worker_errors_reach_the_caller_and_ctrl_c_does_not_stop_it(street):
    import os
    import signal

    worker = ProcessWorker("cnnslam.registration:Registration", {}, "registration")
    try:
        worker.post("align", np.eye(4))  # nothing prepared: its error comes with the next answer
        with pytest.raises(AttributeError, match="NoneType"):
            worker.call("prepare", street)
        # The mapper decides what Ctrl-C means; the worker goes on answering.
        os.kill(worker._proc.pid, signal.SIGINT)
        assert worker.call("prepare", street, after=("sparse",)) == (0, "")
    finally:
        worker.close()
    assert worker._proc.returncode == 0
    broken = ProcessWorker("cnnslam.registration:NoSuchThing", {}, "registration")
    with pytest.raises(AttributeError, match="NoSuchThing"):
        broken.call("prepare", street)
    broken.close()
