# SPDX-License-Identifier: MIT
"""The pose graph (paper Sec. IV): CNN translation and IMU rotation factors on one Pose3 per scan.

Factor shapes, and why they are exact although they reuse gtsam's C++ BetweenFactorPose3:
- Translation only: a Pose3 between factor whose measured rotation is the current guess of the
  relative rotation and whose rotation block is uninformative (free_rotation_sigma_rad). Its
  translation residual is R_m^T (R_i^T (t_j - t_i) - t_meas) up to the factor V(w)^-1 of the Pose3
  log, so it is zero exactly when the relative translation equals the measurement, whatever the
  rotations; only the residual's metric is rotated by the guess (covariance rotated to match).
  A gtsam.CustomFactor would be exact too, but the Python wrapper copies all Values on each call
  made from inside the optimiser: O(K) per factor, 40 s for 4541 poses instead of 0.3 s.
- Rotation only: the rotation half of the Pose3 log depends on rotations alone, so a between
  factor with an uninformative translation block (free_translation_sigma_m) is exactly
  Log(R_meas^T R_i^T R_j).
The weak blocks also keep every system determinate, so iSAM2's Cholesky never meets a pose whose
rotation or translation has no factor at all.
"""

from __future__ import annotations

import logging
import time

import gtsam
import numpy as np
from gtsam.symbol_shorthand import B, V, X

log = logging.getLogger(__name__)

WORLD_GRAVITY_DIR = (0.0, 0.0, -1.0)  # gravity points down the world z axis (REP-103, z up)
VELOCITY_PRIOR_SIGMA_M_S = 2.0  # weak: the first velocity is only a guess from the poses
STILL_VELOCITY_SIGMA_M_S = 0.02  # a log that starts standing still (the IMU says so)
BIAS_PRIOR_SIGMAS = (0.1, 0.1, 0.1, 0.01, 0.01, 0.01)  # accel m/s^2, gyro rad/s at the start


def _pose(T: np.ndarray) -> gtsam.Pose3:
    return gtsam.Pose3(np.asarray(T, dtype=np.float64))


def _block_cov(rot_cov: np.ndarray, trans_cov: np.ndarray) -> np.ndarray:
    """6x6 covariance in gtsam's Pose3 tangent order (rotation, translation)."""
    cov = np.zeros((6, 6))
    cov[:3, :3] = rot_cov
    cov[3:, 3:] = trans_cov
    return cov


class PoseGraph:
    """Poses X(i) = T_world_lidar of scan i, optimised in batch (LM) or incrementally (iSAM2)."""

    def __init__(
        self,
        robust_kernel: str = "huber",
        robust_threshold: float = 1.345,
        prior_sigma_rad: float = 1e-4,
        prior_sigma_m: float = 1e-4,
        free_rotation_sigma_rad: float = 10.0,
        mode: str = "batch",
        max_iterations: int = 100,
        free_translation_sigma_m: float = 1.0e3,
        relinearize_threshold: float = 0.1,
        relinearize_skip: int = 10,
        factorization: str = "QR",
        accel_bias_rw_m_s3_sqrt_hz: float = 3.0e-4,
        gyro_bias_rw_rad_s2_sqrt_hz: float = 2.0e-5,
        tilt_prior_sigma_rad: float | None = None,
    ) -> None:
        if robust_kernel not in ("huber", "cauchy", "none"):
            raise ValueError(f"robust_kernel must be huber, cauchy or none, got {robust_kernel!r}")
        if mode not in ("batch", "incremental"):
            raise ValueError(f"mode must be batch or incremental, got {mode!r}")
        self.robust_kernel = robust_kernel
        self.robust_threshold = robust_threshold
        self.prior_sigmas = np.array([prior_sigma_rad] * 3 + [prior_sigma_m] * 3)
        # tilt_prior_sigma_rad: the first pose's roll and pitch (about its x and y axes) are
        # left to the ImuFactors, whose accelerometer against the registered positions finds
        # the direction of gravity; the first sweep's specific force misreads it by the start's
        # acceleration (1.05 deg on the simulated KITTI 09: 0.18 m/s^2 that the velocities
        # cannot absorb once the car turns, 0.45 % t_err against 0.05 % with the true gravity).
        # poses() stay in the frame of the first pose.
        self.free_tilt = tilt_prior_sigma_rad is not None
        if self.free_tilt:
            self.prior_sigmas[:2] = tilt_prior_sigma_rad
        self.free_rotation_sigma_rad = free_rotation_sigma_rad
        self.free_translation_sigma_m = free_translation_sigma_m
        self.mode = mode
        self.max_iterations = max_iterations
        # Bias random walks per sqrt(s): accel then gyro, as gtsam's ConstantBias orders them.
        self.bias_rw_sigmas = np.array(
            [accel_bias_rw_m_s3_sqrt_hz] * 3 + [gyro_bias_rw_rad_s2_sqrt_hz] * 3
        )
        self._graph = gtsam.NonlinearFactorGraph()  # every factor, for errors and batch LM
        self._values = gtsam.Values()  # latest estimate (initial guesses until optimised)
        self._indices: list[int] = []
        self._new_factors = gtsam.NonlinearFactorGraph()  # not yet given to iSAM2
        self._new_values = gtsam.Values()
        self._isam: gtsam.ISAM2 | None = None
        self._stale = False  # iSAM2 holds a newer estimate than _values
        if mode == "incremental":
            params = gtsam.ISAM2Params()
            params.setRelinearizeThreshold(relinearize_threshold)
            params.relinearizeSkip = relinearize_skip
            params.setFactorization(factorization)
            self._isam = gtsam.ISAM2(params)

    # -- variables and factors -------------------------------------------------------------

    def add_pose(self, i: int, initial_T: np.ndarray) -> None:
        """A new scan pose with its initial guess (in the first pose's frame); the first pose
        gets the anchoring prior."""
        if self._values.exists(X(i)):
            raise ValueError(f"pose {i} was already added")
        if self.free_tilt and self._indices:
            initial_T = self._first_pose() @ initial_T  # the graph's frame is gravity's
        self._insert(X(i), _pose(initial_T))
        self._indices.append(i)
        if len(self._indices) == 1:
            self.add_prior(i, initial_T)

    def add_prior(self, i: int, T: np.ndarray, sigmas: np.ndarray | None = None) -> None:
        """A prior on pose i; sigmas (6,) are rotation rad then translation m."""
        sig = self.prior_sigmas if sigmas is None else np.asarray(sigmas, dtype=np.float64)
        noise = gtsam.noiseModel.Diagonal.Sigmas(sig)
        self._add(gtsam.PriorFactorPose3(X(i), _pose(T), noise))

    def add_translation(self, i: int, j: int, t: np.ndarray, cov: np.ndarray) -> None:
        """Translation of scan j in the frame of scan i (m), rotation left free."""
        R_m = self._relative_rotation(i, j)
        # The residual is R_m^T (t_ij - t): its covariance is the measured one seen from R_m.
        trans_cov = R_m.T @ np.asarray(cov, dtype=np.float64) @ R_m
        rot_cov = np.eye(3) * self.free_rotation_sigma_rad**2
        noise = self._robust(gtsam.noiseModel.Gaussian.Covariance(_block_cov(rot_cov, trans_cov)))
        measured = gtsam.Pose3(gtsam.Rot3(R_m), np.asarray(t, dtype=np.float64))
        self._add(gtsam.BetweenFactorPose3(X(i), X(j), measured, noise))

    def add_rotation(
        self, i: int, j: int, R: np.ndarray, cov: np.ndarray, robust: bool = True
    ) -> None:
        """Relative rotation R_i^T R_j with its covariance (rad^2, right perturbation).
        robust: under the robust kernel; the IMU's are not (like its ImuFactors, they have no
        outliers, and a kernel at their 1e-5 rad sigmas lets the attitude slip: gravity then
        leaks into the preintegrated velocity, 3 % of a tunnel's length)."""
        Ti, Tj = self._guess(i), self._guess(j)
        t_guess = Ti[:3, :3].T @ (Tj[:3, 3] - Ti[:3, 3])
        trans_cov = np.eye(3) * self.free_translation_sigma_m**2
        noise = gtsam.noiseModel.Gaussian.Covariance(_block_cov(cov, trans_cov))
        noise = self._robust(noise) if robust else noise
        measured = gtsam.Pose3(gtsam.Rot3(np.asarray(R, dtype=np.float64)), t_guess)
        self._add(gtsam.BetweenFactorPose3(X(i), X(j), measured, noise))

    def add_relative(self, i: int, j: int, T: np.ndarray, information: np.ndarray) -> None:
        """Pose of scan j in the frame of scan i with its 6x6 information (rotation then
        translation, right perturbation): registration results and loops."""
        info = 0.5 * (information + information.T)
        noise = self._robust(gtsam.noiseModel.Gaussian.Information(info))
        self._add(gtsam.BetweenFactorPose3(X(i), X(j), _pose(T), noise))

    def add_gravity(
        self,
        i: int,
        g_dir_in_body: np.ndarray,
        sigma_rad: float,
        g_dir_in_world: np.ndarray = WORLD_GRAVITY_DIR,
    ) -> None:
        """Roll and pitch of pose i: the gravity measured in the body, rotated, points down."""
        noise = self._robust(gtsam.noiseModel.Isotropic.Sigma(2, sigma_rad))
        n_ref = gtsam.Unit3(np.asarray(g_dir_in_world, dtype=np.float64))
        b_meas = gtsam.Unit3(np.asarray(g_dir_in_body, dtype=np.float64))
        self._add(gtsam.AttitudeFactorPose3(X(i), n_ref, noise, b_meas))

    def add_imu_preintegrated(
        self,
        i: int,
        j: int,
        pim: gtsam.PreintegratedImuMeasurements,
        still: bool = False,
    ) -> None:
        """Full-IMU mode: an ImuFactor between scans i and j with velocity V and bias B states.
        still: the first of them starts at rest (its velocity prior is zero and tight)."""
        if not self._values.exists(V(i)):
            # The log may start moving: the first velocity comes from the pose guesses.
            Ti, Tj = self._guess(i), self._guess(j)
            v0 = (Tj[:3, 3] - Ti[:3, 3]) / max(pim.deltaTij(), 1e-6)
            sigma = VELOCITY_PRIOR_SIGMA_M_S
            if still:
                v0, sigma = np.zeros(3), STILL_VELOCITY_SIGMA_M_S
            self._insert(V(i), v0)
            # The bias the measurement was integrated with (the gyro bias of a still start) is
            # the prior's mean: a zero mean would pull the graph to undo it.
            bias = pim.biasHat()
            self._insert(B(i), bias)
            vel_noise = gtsam.noiseModel.Isotropic.Sigma(3, sigma)
            self._add(gtsam.PriorFactorVector(V(i), v0, vel_noise))
            bias_noise = gtsam.noiseModel.Diagonal.Sigmas(np.array(BIAS_PRIOR_SIGMAS))
            self._add(gtsam.PriorFactorConstantBias(B(i), bias, bias_noise))
        if not self._values.exists(V(j)):
            Ti, Tj = self._guess(i), self._guess(j)
            dt = max(pim.deltaTij(), 1e-6)
            self._insert(V(j), (Tj[:3, 3] - Ti[:3, 3]) / dt)
            self._insert(B(j), self._current().atConstantBias(B(i)))
        self._add(gtsam.ImuFactor(X(i), V(i), X(j), V(j), B(i), pim))
        sig = self.bias_rw_sigmas * np.sqrt(max(pim.deltaTij(), 1e-6))
        self._add(
            gtsam.BetweenFactorConstantBias(
                B(i), B(j), gtsam.imuBias.ConstantBias(), gtsam.noiseModel.Diagonal.Sigmas(sig)
            )
        )

    # -- solving ---------------------------------------------------------------------------

    def update(self) -> None:
        """Incremental mode: hand the factors and poses added since the last call to iSAM2."""
        if self._isam is None:
            raise RuntimeError("update() needs mode='incremental'")
        if self._new_factors.size() == 0 and self._new_values.size() == 0:
            return
        self._isam.update(self._new_factors, self._new_values)
        self._new_factors = gtsam.NonlinearFactorGraph()
        self._new_values = gtsam.Values()
        self._stale = True

    def optimize(self) -> dict:
        """Solve with Levenberg-Marquardt; in incremental mode, from the iSAM2 estimate."""
        start = time.perf_counter()
        initial_error = self._graph.error(self._current())
        if self._isam is not None:
            # The iSAM2 estimate is the online preview; relinearisation thresholds leave it a
            # few mm from the optimum, so the final answer polishes it with batch LM.
            self.update()
            self._current()
        params = gtsam.LevenbergMarquardtParams()
        params.setMaxIterations(self.max_iterations)
        optimizer = gtsam.LevenbergMarquardtOptimizer(self._graph, self._values, params)
        self._values = optimizer.optimize()
        iterations = optimizer.iterations()
        info = {
            "mode": self.mode,
            "iterations": int(iterations),
            "initial_error": float(initial_error),
            "final_error": float(self._graph.error(self._values)),
            "time_s": time.perf_counter() - start,
            "poses": len(self._indices),
            "factors": int(self._graph.size()),
        }
        log.info(
            "pose graph: %d poses, %d factors, error %.4g -> %.4g in %d iterations (%.2f s)",
            info["poses"],
            info["factors"],
            info["initial_error"],
            info["final_error"],
            info["iterations"],
            info["time_s"],
        )
        return info

    # -- results ---------------------------------------------------------------------------

    def indices(self) -> list[int]:
        """Scan indices of the poses, in the order poses() returns them."""
        return sorted(self._indices)

    def poses(self) -> np.ndarray:
        """Current estimate of every pose, (K, 4, 4) float64 in index order."""
        values = self._current()
        P = np.stack([values.atPose3(X(i)).matrix() for i in self.indices()])
        if self.free_tilt and len(P):
            P = np.linalg.inv(values.atPose3(X(self._indices[0])).matrix()) @ P
        return P

    def marginal_covariances(self) -> np.ndarray:
        """Marginal covariances (K, 6, 6): rotation rad then translation m, body frame."""
        if self._isam is not None:
            self.update()
            return np.stack([self._isam.marginalCovariance(X(i)) for i in self.indices()])
        marginals = gtsam.Marginals(self._graph, self._values)
        return np.stack([marginals.marginalCovariance(X(i)) for i in self.indices()])

    def __len__(self) -> int:
        return len(self._indices)

    # -- internals -------------------------------------------------------------------------

    def _robust(self, base: gtsam.noiseModel.Base) -> gtsam.noiseModel.Base:
        if self.robust_kernel == "none":
            return base
        if self.robust_kernel == "huber":
            kernel = gtsam.noiseModel.mEstimator.Huber.Create(self.robust_threshold)
        else:
            kernel = gtsam.noiseModel.mEstimator.Cauchy.Create(self.robust_threshold)
        return gtsam.noiseModel.Robust.Create(kernel, base)

    def _add(self, factor: gtsam.NonlinearFactor) -> None:
        self._graph.add(factor)
        if self._isam is not None:
            self._new_factors.add(factor)

    def _insert(self, key: int, value: object) -> None:
        self._values.insert(key, value)
        if self._isam is not None:
            self._new_values.insert(key, value)

    def _current(self) -> gtsam.Values:
        """The latest estimate; in incremental mode, iSAM2's merged with not-yet-given guesses."""
        if self._isam is not None and self._stale:
            estimate = self._isam.calculateEstimate()
            estimate.insert(self._new_values)
            self._values = estimate
            self._stale = False
        return self._values

    def _first_pose(self) -> np.ndarray:
        """The first pose's latest estimate (one key of iSAM2's, not all of them)."""
        k = X(self._indices[0])
        if self._isam is not None and self._stale and self._isam.valueExists(k):
            return self._isam.calculateEstimatePose3(k).matrix()
        return self._values.atPose3(k).matrix()

    def _guess(self, i: int) -> np.ndarray:
        if not self._values.exists(X(i)):
            raise ValueError(f"pose {i} must be added (add_pose) before its factors")
        # The cached guess, not iSAM2's estimate: recomputing that per factor is O(K).
        return self._values.atPose3(X(i)).matrix()

    def _relative_rotation(self, i: int, j: int) -> np.ndarray:
        Ti, Tj = self._guess(i), self._guess(j)
        return Ti[:3, :3].T @ Tj[:3, :3]


def pose_graph(cfg, imu_cfg) -> PoseGraph:
    """The PoseGraph of a GraphConfig (and the bias random walks of an ImuConfig)."""
    return PoseGraph(
        robust_kernel=cfg.robust_kernel,
        robust_threshold=cfg.robust_threshold,
        prior_sigma_rad=cfg.prior_sigma_rad,
        prior_sigma_m=cfg.prior_sigma_m,
        free_rotation_sigma_rad=cfg.free_rotation_sigma_rad,
        mode=cfg.mode,
        max_iterations=cfg.max_iterations,
        accel_bias_rw_m_s3_sqrt_hz=imu_cfg.accel_bias_rw_m_s3_sqrt_hz,
        gyro_bias_rw_rad_s2_sqrt_hz=imu_cfg.gyro_bias_rw_rad_s2_sqrt_hz,
        tilt_prior_sigma_rad=cfg.tilt_prior_sigma_rad if cfg.imu_mode == "preintegration" else None,
    )
