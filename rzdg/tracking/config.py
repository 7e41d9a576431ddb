"""Tracker configuration: per-class association and life-cycle settings, as plain dicts.

The settings live in the ``tracker`` section of the geo-localization configs
(``configs/geoloc/*.py``); they are plain Python, so both ``mmengine.Config.fromfile`` and
:func:`load_tracker_config` read them.
"""
from __future__ import annotations

import copy
import runpy
from dataclasses import dataclass, fields
from pathlib import Path

from rzdg.tracking.association import MATCHERS, METRICS

@dataclass(frozen=True)
class ClassTrackerConfig:
    """Settings of one class: ``gate`` is a max distance (m) for ``dist_3d``, in sigmas for
    ``m_dis``, or a min (G)IoU; ``gate_per_m`` widens a ``dist_3d`` gate by that many metres
    per metre of range; ``nms_iou``: before association, a detection whose BEV IoU with a
    higher-scored one of its class exceeds this is dropped (None: all kept, as AB3DMOT)."""

    metric: str = 'dist_3d'
    gate: float = 2.0
    matcher: str = 'hungarian'
    min_hits: int = 1
    max_age: int = 1
    gate_per_m: float = 0.0
    nms_iou: float | None = None

    def __post_init__(self):
        if self.metric not in METRICS:
            raise ValueError(f'unknown metric {self.metric!r}; expected one of {METRICS}')
        if self.matcher not in MATCHERS:
            raise ValueError(f'unknown matcher {self.matcher!r}; expected one of {MATCHERS}')
        if self.gate_per_m and self.metric != 'dist_3d':
            raise ValueError('gate_per_m applies to the dist_3d metric only')
        if self.nms_iou is not None and not 0.0 <= self.nms_iou < 1.0:
            raise ValueError(f'nms_iou must be in [0, 1) or None, got {self.nms_iou}')

    @classmethod
    def from_dict(cls, cfg: dict) -> 'ClassTrackerConfig':
        names = {f.name for f in fields(cls)}
        unknown = set(cfg) - names
        if unknown:
            raise ValueError(f'unknown class tracker keys {sorted(unknown)}; expected '
                             f'{sorted(names)}')
        return cls(**cfg)


def load_tracker_config(source) -> dict:
    """A tracker config from a dict (``tracker=`` wrapper optional) or from the ``tracker``
    section of a config file. Returns a fresh dict."""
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
    return copy.deepcopy(dict(cfg.get('tracker', cfg)))
