"""Tracker configuration: per-class association and life-cycle settings, as plain dicts.

A tracker config file (``configs/tracker/*.py``) defines ``tracker = dict(...)`` with the keys of
:data:`PAPER_TRACKER`; it is plain Python, so both ``mmengine.Config.fromfile`` and
:func:`load_tracker_config` read it.
"""
from __future__ import annotations

import copy
import runpy
from dataclasses import dataclass, fields
from pathlib import Path

from rzdg.tracking.association import MATCHERS, METRICS

FRAMES = ('sensor', 'world')

# The authors' AB3DMOT settings (their public patch): tracking in the sensor frame, one
# Hungarian / dist_3d tracker per class, AB3DMOT's filter noise and start-up rule.
PAPER_TRACKER = dict(
    type='RZDGTracker',
    frame='sensor',
    score_thr=0.2,
    use_timestamps=False,
    early_output=True,
    kf=dict(init_std=10 ** 0.5, init_vel_std=100.0, process_std=1.0, process_vel_std=0.1,
            meas_std=1.0, meas_std_per_m=0.0, meas_yaw_std_rad=1.0),
    classes=dict(
        road_beacon=dict(metric='dist_3d', gate=2.0, matcher='hungarian', min_hits=3,
                         max_age=2),
        barrier=dict(metric='dist_3d', gate=2.0, matcher='hungarian', min_hits=1, max_age=1)),
    merge=None,
)

# The best setting measured by tools/benchmark_geo.py (see the README section
# "Geo-localization"): track static objects in the scene's ENU frame, where they stay put,
# trust near detections more, and let the gate grow with range (heading noise moves far
# detections more).
DEFAULT_TRACKER = dict(
    type='RZDGTracker',
    frame='world',
    score_thr=0.2,
    use_timestamps=True,
    early_output=False,
    kf=dict(init_std=1.0, init_vel_std=0.5, process_std=0.05, process_vel_std=0.05,
            meas_std=0.1, meas_std_per_m=0.035, meas_yaw_std_rad=1.0),
    classes=dict(
        road_beacon=dict(metric='dist_3d', gate=2.0, matcher='hungarian', min_hits=2,
                         max_age=4, gate_per_m=0.1),
        barrier=dict(metric='dist_3d', gate=2.0, matcher='hungarian', min_hits=2, max_age=4,
                     gate_per_m=0.1)),
    # tracklets of one static object split by a lost track are merged (rzdg.geo.merge)
    merge=dict(dist_m=1.0, sigma_k=2.0, max_m=3.0),
)


@dataclass(frozen=True)
class ClassTrackerConfig:
    """Settings of one class: ``gate`` is a max distance (m) for ``dist_3d``, in sigmas for
    ``m_dis``, or a min (G)IoU; ``gate_per_m`` widens a ``dist_3d`` gate by that many metres
    per metre of range."""

    metric: str = 'dist_3d'
    gate: float = 2.0
    matcher: str = 'hungarian'
    min_hits: int = 1
    max_age: int = 1
    gate_per_m: float = 0.0

    def __post_init__(self):
        if self.metric not in METRICS:
            raise ValueError(f'unknown metric {self.metric!r}; expected one of {METRICS}')
        if self.matcher not in MATCHERS:
            raise ValueError(f'unknown matcher {self.matcher!r}; expected one of {MATCHERS}')
        if self.gate_per_m and self.metric != 'dist_3d':
            raise ValueError('gate_per_m applies to the dist_3d metric only')

    @classmethod
    def from_dict(cls, cfg: dict) -> 'ClassTrackerConfig':
        names = {f.name for f in fields(cls)}
        unknown = set(cfg) - names
        if unknown:
            raise ValueError(f'unknown class tracker keys {sorted(unknown)}; expected '
                             f'{sorted(names)}')
        return cls(**cfg)


def load_tracker_config(source=None) -> dict:
    """A tracker config from a file path, a dict (``tracker=`` wrapper optional) or ``None``
    (:data:`DEFAULT_TRACKER`). Returns a fresh dict."""
    if source is None:
        return copy.deepcopy(DEFAULT_TRACKER)
    if isinstance(source, dict):
        cfg = source
    else:
        path = Path(source)
        if not path.is_file():
            raise FileNotFoundError(f'{path}: tracker config not found')
        namespace = runpy.run_path(str(path))
        if '_base_' in namespace:  # inheritance needs mmengine (optional dependency)
            from mmengine.config import Config
            namespace = Config.fromfile(str(path)).to_dict()
        if 'tracker' not in namespace:
            raise ValueError(f'{path}: a tracker config must define `tracker = dict(...)`')
        cfg = namespace['tracker']
    cfg = dict(cfg.get('tracker', cfg))
    if cfg.get('frame', 'sensor') not in FRAMES:
        raise ValueError(f'tracker frame must be one of {FRAMES}, got {cfg["frame"]!r}')
    return copy.deepcopy(cfg)
