"""AB3DMOT-style multi-object tracker: one tracker per class, Kalman prediction, gated
one-to-one association, life cycle; confirmed tracks come out as :class:`Tracklet`s.

Boxes are ``(x, y, z_bottom, l, w, h, yaw)`` in one z-up metric frame per step: the frame's
LiDAR frame (``frame='sensor'``, the paper: static objects move with minus the ego motion) or
the scene's ENU frame (``frame='world'``: static objects stay put).  The caller converts boxes
(see :mod:`rzdg.geo.pipeline`); the tracker itself does not care which frame it is.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rzdg.tracking.association import cost_matrix, gate_to_cost, match
from rzdg.tracking.batch_kf import BatchedCVKF
from rzdg.tracking.config import FRAMES, PAPER_TRACKER, ClassTrackerConfig
from rzdg.tracking.lifecycle import LifeCycle, Track
from rzdg.tracking.motion import KFParams


@dataclass
class Tracklet:
    """A confirmed track: the detections it was built from, in time order."""

    track_id: int
    cls: str
    steps: np.ndarray      # tracker step of each observation
    det_ids: np.ndarray    # caller's detection id of each observation
    scores: np.ndarray

    def __len__(self):
        return len(self.det_ids)


class ClassTracker:
    """Tracker of one class: the Kalman states of all its tracks in one
    :class:`~rzdg.tracking.batch_kf.BatchedCVKF` (row i is ``tracks[i]``)."""

    def __init__(self, cls: str, cfg: ClassTrackerConfig, kf_params: KFParams,
                 early_output: bool = False, id_source=None):
        self.cls, self.cfg, self.kf_params = cls, cfg, kf_params
        self.life = LifeCycle(cfg.min_hits, cfg.max_age, early_output)
        self._next_id = id_source or _Counter()
        self.kf = BatchedCVKF(kf_params)
        self.tracks: list[Track] = []
        self.finished: list[Track] = []
        self._gate = gate_to_cost(cfg.metric, cfg.gate)

    def step(self, step: int, boxes, scores, det_ids, ranges, dt: float = 1.0) -> list:
        """Process one step's detections of this class; returns the track id of each."""
        kf = self.kf
        if self.tracks:
            kf.predict(dt)
        out = [-1] * len(boxes)
        if self.tracks and len(boxes):
            det_var = trk_var = None
            if self.cfg.metric == 'm_dis':
                p = self.kf_params
                det_var = (p.meas_std + p.meas_std_per_m * np.asarray(ranges)) ** 2
                trk_var = kf.var[:, :3]
            cost = cost_matrix(self.cfg.metric, boxes, kf.boxes(), det_var, trk_var)
            gate = self._gate
            if self.cfg.gate_per_m:
                gate = gate + self.cfg.gate_per_m * ranges
            matches, new_dets, missed = match(cost, gate, self.cfg.matcher)
            if len(matches):
                kf.update(matches[:, 1], boxes[matches[:, 0]], ranges[matches[:, 0]])
        else:
            matches = np.zeros((0, 2), dtype=np.int64)
            new_dets, missed = np.arange(len(boxes)), np.arange(len(self.tracks))
        scores_l, ids_l = scores.tolist(), det_ids.tolist()
        for d, t in matches.tolist():
            trk = self.tracks[t]
            self.life.hit(trk, step, ids_l[d], scores_l[d])
            out[d] = trk.track_id
        dead = False
        for t in missed.tolist():
            trk = self.tracks[t]
            self.life.miss(trk)
            dead = dead or self.life.is_dead(trk)
        if len(new_dets):
            kf.add(boxes[new_dets])
        for d in new_dets.tolist():
            trk = Track(self._next_id(), self.cls, born_step=step)
            self.life.birth(trk, step, ids_l[d], scores_l[d])
            self.tracks.append(trk)
            out[d] = trk.track_id
        if dead:   # only missed tracks can die
            alive = [not self.life.is_dead(t) for t in self.tracks]
            self.finished += [t for t, a in zip(self.tracks, alive) if not a and t.confirmed]
            self.tracks = [t for t, a in zip(self.tracks, alive) if a]
            kf.keep(np.array(alive))
        return out


class _Counter:
    def __init__(self):
        self.value = 0

    def __call__(self) -> int:
        self.value += 1
        return self.value


class RZDGTracker:
    """Per-class AB3DMOT-style tracker (the paper's extension of AB3DMOT).

    Args mirror a tracker config (:data:`rzdg.tracking.config.PAPER_TRACKER`): ``classes`` maps
    a class name to its :class:`ClassTrackerConfig` dict (``'default'`` covers others),
    ``score_thr`` drops weaker detections, ``use_timestamps`` makes the velocity per second
    (else per step, as AB3DMOT), ``kf`` the :class:`KFParams`, ``frame`` records which frame
    the caller feeds (``'sensor'`` or ``'world'``), ``merge`` the caller's tracklet merging
    settings (:mod:`rzdg.geo.merge`; None: off), kept here so one config holds the whole stage.
    """

    def __init__(self, classes: dict | None = None, frame: str = 'sensor',
                 score_thr: float = 0.2, use_timestamps: bool = False,
                 early_output: bool = False, kf: dict | None = None,
                 merge: dict | None = None, **unused):
        unused.pop('type', None)
        if unused:
            raise ValueError(f'unknown tracker keys {sorted(unused)}')
        if frame not in FRAMES:
            raise ValueError(f'tracker frame must be one of {FRAMES}, got {frame!r}')
        self.frame, self.score_thr = frame, float(score_thr)
        self.use_timestamps, self.early_output = bool(use_timestamps), bool(early_output)
        classes = PAPER_TRACKER['classes'] if classes is None else classes
        self.class_cfgs = {c: ClassTrackerConfig.from_dict(dict(v)) for c, v in classes.items()}
        self.kf_params = KFParams.from_dict(kf)
        self.merge = None if merge is None else dict(merge)
        self.reset()

    @classmethod
    def from_config(cls, cfg: dict) -> 'RZDGTracker':
        return cls(**{k: v for k, v in cfg.items() if k != 'type'})

    def reset(self):
        """Forget all tracks (call between scenes)."""
        self._ids = _Counter()
        self._trackers: dict[str, ClassTracker] = {}
        self._step, self._last_time = 0, None

    def _tracker(self, cls: str) -> ClassTracker:
        if cls not in self._trackers:
            cfg = self.class_cfgs.get(cls, self.class_cfgs.get('default'))
            if cfg is None:
                raise ValueError(f'no tracker settings for class {cls!r} (configured: '
                                 f'{sorted(self.class_cfgs)}; add a "default" entry)')
            self._trackers[cls] = ClassTracker(cls, cfg, self.kf_params, self.early_output,
                                               self._ids)
        return self._trackers[cls]

    def step(self, boxes, classes, scores=None, det_ids=None, ranges=None,
             timestamp: float | None = None) -> np.ndarray:
        """Track one frame.  ``boxes`` (N, 7), ``classes`` (N,) names, ``scores`` (N,)
        (default 1), ``det_ids`` the caller's ids (default 0..N-1), ``ranges`` (N,) metres from
        the sensor (default 0).  Returns each detection's track id, -1 below ``score_thr``."""
        boxes = np.asarray(boxes, dtype=np.float64).reshape(-1, 7)
        n = len(boxes)
        classes = np.asarray(classes, dtype=object).reshape(n)
        scores = np.ones(n) if scores is None else np.asarray(scores, np.float64).reshape(n)
        det_ids = np.arange(n) if det_ids is None else np.asarray(det_ids).reshape(n)
        ranges = np.zeros(n) if ranges is None else np.asarray(ranges, np.float64).reshape(n)
        dt = 1.0
        if self.use_timestamps and timestamp is not None:
            if self._last_time is not None:
                dt = float(timestamp - self._last_time)
                if dt <= 0:
                    raise ValueError(f'timestamps must increase: {timestamp} after '
                                     f'{self._last_time}')
            self._last_time = float(timestamp)
        out = np.full(n, -1, dtype=np.int64)
        groups = {cls: [] for cls in self._trackers}
        for i, (cls, score) in enumerate(zip(classes.tolist(), scores.tolist())):
            if score >= self.score_thr:
                groups.setdefault(cls, []).append(i)
        for cls in sorted(groups):
            sel = np.array(groups[cls], dtype=np.int64)
            out[sel] = self._tracker(cls).step(self._step, boxes[sel], scores[sel],
                                               det_ids[sel], ranges[sel], dt)
        self._step += 1
        return out

    def finish(self) -> list[Tracklet]:
        """End the sequence: every confirmed track, dead or alive, as a tracklet (by id)."""
        tracks = []
        for trk in self._trackers.values():
            tracks += trk.finished + [t for t in trk.tracks if t.confirmed]
        out = []
        for t in sorted(tracks, key=lambda t: t.track_id):
            steps, ids = zip(*t.observations)
            out.append(Tracklet(t.track_id, t.cls, np.array(steps), np.array(ids),
                                np.array(t.scores)))
        return out

    def track(self, frames) -> list[Tracklet]:
        """Run a whole sequence of ``dict(boxes=, classes=, scores=, det_ids=, ranges=,
        timestamp=)`` and return its tracklets (the tracker is reset first)."""
        self.reset()
        for frame in frames:
            self.step(**frame)
        return self.finish()
