"""Tracklet fusion: one position per tracklet from its observations.

- ``lf``: the paper's last frame: the observation of the tracklet's last frame.
- ``wa``: the paper's "weighted average" ("the center of each tracklet and averaging the
  GPS/IMU data for frames in that tracklet"): the mean of the tracklet's camera-frame
  positions, transformed with the mean of its frames' GNSS/INS poses (positions averaged in
  the scene's ENU frame, angles by circular means, never raw longitudes or headings).
- ``mean``: every observation transformed to the scene ENU frame first, then averaged there.
- ``wmean``: as ``mean``, weighted by score / sigma_i^2 with sigma_i^2 = sigma0^2 +
  (sigma_per_m * range_i)^2: near observations (smaller box error, less leverage of heading
  error) count more.
- ``robust``: ``wmean`` started at the weighted median, then re-weighted with Tukey's biweight
  so that observations more than ``robust_c`` scaled sigmas from the estimate
  (mis-associations, outlier boxes) drop out entirely.  The scale comes from the data (median
  absolute residual in model sigmas, at least ``min_scale``): when the observations agree
  better than the noise model says, a wrong observation stands out all the same.  With two
  observations or fewer it takes the better (nearer, higher-scored) one.
- ``nearest``: the observation closest to the sensor.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rzdg.geo.exact import SceneFrame
from rzdg.geo.paper import PAPER_TRANSFORMS, paper_rect_to_latlon
from rzdg.structures.frames import Pose

FUSIONS = ('lf', 'wa', 'mean', 'wmean', 'robust', 'nearest')
TRANSFORMS = ('exact', *PAPER_TRANSFORMS)


@dataclass(frozen=True)
class FusionParams:
    """Observation noise model of the fusions (m, m per m of range): the geo config's
    ``fusion`` section less its ``method``."""

    sigma0_m: float
    sigma_per_m: float
    robust_c: float      # Tukey biweight cut-off, in (scaled) sigmas
    min_scale: float     # floor of the data-driven residual scale
    iterations: int


@dataclass
class SceneObservations:
    """Every detection of a scene, flattened: ``frame_idx`` into the scene's frames, ``rect``
    the box's bottom centre in camera-rect, ``enu`` its position in the scene ENU frame by the
    chosen transform, ``range_m`` its horizontal distance from the sensor, ``score``."""

    frame_idx: np.ndarray
    rect: np.ndarray
    enu: np.ndarray
    range_m: np.ndarray
    score: np.ndarray


def circular_mean_deg(angles_deg, weights=None) -> float:
    """Mean direction of angles in degrees, in [0, 360)."""
    rad = np.radians(np.asarray(angles_deg, dtype=np.float64))
    w = np.ones_like(rad) if weights is None else np.asarray(weights, np.float64)
    return float(np.degrees(np.arctan2((w * np.sin(rad)).sum(), (w * np.cos(rad)).sum()))
                 % 360.0)


def mean_pose(scene: SceneFrame, frame_idx) -> Pose:
    """Average of some frames' poses: positions in the scene's ENU frame, angles circularly."""
    idx = np.asarray(frame_idx)
    lat, lon, h = scene.to_wgs84(scene.imu_positions[idx].mean(axis=0))
    poses = [scene.poses[i] for i in idx]

    def signed(angle_deg):
        return (angle_deg + 180.0) % 360.0 - 180.0

    return Pose(float(lat[0]), float(lon[0]), float(h[0]),
                signed(circular_mean_deg([p.roll_deg for p in poses])),
                signed(circular_mean_deg([p.pitch_deg for p in poses])),
                circular_mean_deg([p.yaw_deg for p in poses]))


def observation_enu(scene: SceneFrame, frame_idx, rect, transform: str) -> np.ndarray:
    """Each observation's camera-rect bottom centre -> scene ENU (K, 3) by one transform."""
    frame_idx = np.asarray(frame_idx, dtype=np.int64)
    rect = np.asarray(rect, dtype=np.float64).reshape(-1, 3)
    if transform == 'exact':
        mats = scene.rect_to_enu[frame_idx]
        return np.einsum('kij,kj->ki', mats[:, :3, :3], rect) + mats[:, :3, 3]
    if transform in PAPER_TRANSFORMS:
        # eqs. (1)-(7) from the camera: each frame's pose moved by its calibration's lever arm
        pose = np.array([scene.poses[i].as_array() for i in frame_idx]).reshape(-1, 6)
        lat, lon = paper_rect_to_latlon(rect, pose[:, 0], pose[:, 1], pose[:, 5],
                                        scene.rect_to_imu[frame_idx, :3, 3], transform)
        return scene.from_wgs84(lat, lon, pose[:, 2])
    raise ValueError(f'unknown transform {transform!r}; expected one of {TRANSFORMS}')


def _wa(obs_idx, obs: SceneObservations, scene: SceneFrame, transform: str) -> np.ndarray:
    frames = obs.frame_idx[obs_idx]
    centre = obs.rect[obs_idx].mean(axis=0)
    pose = mean_pose(scene, frames)
    # the mean point is in the camera frame; its calibration is the last frame's
    rect_to_imu = scene.rect_to_imu[frames[-1]]
    if transform == 'exact':
        mat = scene.pose_to_enu(pose) @ rect_to_imu
        return mat[:3, :3] @ centre + mat[:3, 3]
    lat, lon = paper_rect_to_latlon(centre, pose.lat_deg, pose.lon_deg, pose.yaw_deg,
                                    rect_to_imu[:3, 3], transform)
    return scene.from_wgs84(lat, lon, pose.alt_m)[0]


def observation_sigma_m(range_m, params: FusionParams) -> np.ndarray:
    """Modelled 1-sigma position error (m) of an observation at ``range_m``."""
    return np.sqrt(params.sigma0_m ** 2 + (params.sigma_per_m * np.asarray(range_m)) ** 2)


def weighted_median(values, weights) -> float:
    """The value where the cumulative weight (in sorted order) reaches half the total."""
    order = np.argsort(values)
    cum = np.cumsum(weights[order])
    return float(values[order][np.searchsorted(cum, 0.5 * cum[-1])])


def _weighted(points, sigma, scores, params: FusionParams, robust: bool):
    base = np.maximum(scores, 1e-6) / sigma ** 2
    if not robust:
        return (base[:, None] * points).sum(0) / base.sum(), base
    if len(points) <= 2:  # an outlier cannot be told apart: trust the better observation
        k = int(np.argmax(base))
        return points[k].copy(), (np.arange(len(points)) == k).astype(np.float64)
    est = np.array([weighted_median(points[:, k], base) for k in range(3)])
    # residual scale: the median norm of a 2D unit Gaussian is sqrt(2 ln 2)
    resid = np.linalg.norm(points[:, :2] - est[:2], axis=1) / sigma
    scale = max(weighted_median(resid, base) / np.sqrt(2 * np.log(2)), params.min_scale)
    w = base
    for _ in range(params.iterations):
        resid = np.linalg.norm(points[:, :2] - est[:2], axis=1) / sigma
        w = base * np.clip(1 - (resid / (params.robust_c * scale)) ** 2, 0, None) ** 2
        if w.sum() <= 0:  # everything is an "outlier": the model is off, trust the data
            w = base
        new = (w[:, None] * points).sum(0) / w.sum()
        converged = np.abs(new - est).max() < 1e-4
        est = new
        if converged:
            break
    return est, w


def fuse_tracklet(obs_idx, obs: SceneObservations, scene: SceneFrame, method: str = 'wmean',
                  transform: str = 'exact', params: FusionParams | None = None):
    """One tracklet's observations (indices into ``obs``, time order) -> (ENU position (3,),
    1-sigma horizontal uncertainty in m); ``params`` None: the default config's."""
    if params is None:
        from rzdg.geo.config import fusion_params, load_geoloc_config
        params = fusion_params(load_geoloc_config())
    obs_idx = np.asarray(obs_idx, dtype=np.int64)
    if len(obs_idx) == 0:
        raise ValueError('a tracklet needs at least one observation')
    points, ranges = obs.enu[obs_idx], obs.range_m[obs_idx]
    sigma = observation_sigma_m(ranges, params)
    if method == 'lf':
        return points[-1].copy(), float(sigma[-1])
    if method == 'nearest':
        k = int(np.argmin(ranges))
        return points[k].copy(), float(sigma[k])
    if method == 'wa':
        pos = _wa(obs_idx, obs, scene, transform)
        spread = np.linalg.norm(points[:, :2] - points[:, :2].mean(0), axis=1)
        return pos, float(np.sqrt(np.mean(sigma ** 2) / len(sigma) +
                                  (spread ** 2).sum() / max(len(sigma) - 1, 1) / len(sigma)))
    if method == 'mean':
        pos = points.mean(0)
        w = np.ones(len(points))
    elif method in ('wmean', 'robust'):
        pos, w = _weighted(points, sigma, obs.score[obs_idx], params, method == 'robust')
    else:
        raise ValueError(f'unknown fusion {method!r}; expected one of {FUSIONS}')
    # model uncertainty, inflated when the observations scatter more than the model says
    model = 1.0 / np.sqrt((1.0 / sigma ** 2).sum())
    if len(points) > 1:
        resid2 = (np.linalg.norm(points[:, :2] - pos[:2], axis=1) / sigma) ** 2
        chi2 = (w * resid2).sum() / w.sum() * len(points) / (2 * (len(points) - 1))
        model *= np.sqrt(max(1.0, chi2))
    return pos, float(model)
