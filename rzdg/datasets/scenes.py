"""A dataset's scenes as the geo pipeline consumes them: key frames in time order with their
calibration, GNSS/INS pose and boxes (labels, prediction files or in-memory predictions), and
the surveyed ground truth the frames saw. Reading only: noise and smoothing come later."""
from __future__ import annotations

import logging
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from rzdg.format import (IGNORE_CLASS, GeoObject, RZDGFormatError, RZDGRoot,
                                   read_label)
from rzdg.structures.frames import Calibration, Pose

logger = logging.getLogger(__name__)

SPLITS = ('train', 'val', 'test', 'all')


@dataclass
class FrameData:
    """One key frame: its boxes (KITTI camera order ``x y z h w l ry``, bottom centres); boxes
    read from labels also have their ``track_0`` ids (-1: none) and ``occluded`` levels."""

    frame_id: str
    timestamp_s: float
    calib: Calibration
    pose: Pose
    boxes_cam: np.ndarray
    classes: np.ndarray
    scores: np.ndarray
    object_ids: np.ndarray | None = None
    occluded: np.ndarray | None = None


@dataclass
class SceneData:
    """A scene's frames in time order and its ground truth (None: not surveyed);
    ``sweeps_per_key``: frames per key-frame interval (1: key frames only)."""

    scene: str
    frames: list[FrameData]
    gt: list[GeoObject] | None = None
    notes: list[str] = field(default_factory=list)
    sweeps_per_key: int = 1


def split_frames(root: RZDGRoot, split: str) -> list[str]:
    """Frame ids of a split (``all``: every ImageSets list there is)."""
    if split not in SPLITS:
        raise ValueError(f'unknown split {split!r}; expected one of {SPLITS}')
    names = ('train', 'val', 'test') if split == 'all' else (split,)
    ids = []
    for name in names:
        path = root.root / 'ImageSets' / f'{name}.txt'
        if path.is_file():
            ids += root.split(name)
        elif split != 'all':
            raise RZDGFormatError(path, 'missing file')
    return list(dict.fromkeys(ids))


def scene_key_frames(root: RZDGRoot, split: str, pred_dir=None,
                     detections: dict | None = None, sweeps: bool = False) -> dict[str, list[str]]:
    """``{scene: frame ids in time order}``: the split's key frames with labels (GT boxes), a
    prediction file (``pred_dir``) or in-memory predictions (``detections``). ``sweeps``: every
    frame of the split's scenes that has predictions, unannotated sweeps included (the LiDAR
    runs faster than the key frames are annotated: RZDG-Sim 10 Hz / 2.5 Hz, the paper's real
    data 20 Hz / 2 Hz); a detector sees each object in more frames."""
    if sweeps and pred_dir is None and detections is None:
        raise ValueError('sweeps have no labels: geo-localizing every sweep needs predictions')
    wanted = set()
    for frame_id in (split_sweeps(root, split) if sweeps else split_frames(root, split)):
        if detections is not None:
            has = frame_id in detections
        elif pred_dir:
            has = (Path(pred_dir) / f'{frame_id}.txt').is_file()
        else:
            has = root.has_labels(frame_id)
        if has:
            wanted.add(frame_id)
    out, placed = {}, set()
    for scene, seq in root.scenes().items():
        frames = [f for f in seq.frame_ids if f in wanted]
        if frames:
            out[scene] = frames
            placed.update(frames)
    if wanted - placed:
        logger.warning('%d key frames are in no sequences/<scene>.txt and are skipped '
                       '(e.g. %s)', len(wanted - placed), sorted(wanted - placed)[0])
    return out


def split_sweeps(root: RZDGRoot, split: str) -> list[str]:
    """Every frame, in time order, of each scene that holds a key frame of ``split``."""
    keys = set(split_frames(root, split))
    return [f for seq in root.scenes().values() if keys.intersection(seq.frame_ids)
            for f in seq.frame_ids]


def sweeps_per_key_frame(root: RZDGRoot, scene: str, frame_ids) -> int:
    """How many of ``frame_ids``' time steps one key-frame interval of ``scene`` spans (key
    frames: its labelled frames), from the median steps: 1 for key frames, 4 for every sweep of
    RZDG-Sim (10 Hz / 2.5 Hz)."""
    seq = root.scenes()[scene]
    stamps = dict(zip(seq.frame_ids, seq.timestamps_s))
    key_t = [stamps[f] for f in seq.frame_ids if root.has_labels(f)]
    used_t = [stamps[f] for f in frame_ids]
    if len(key_t) < 2 or len(used_t) < 2:
        return 1
    return max(1, int(round(float(np.median(np.diff(key_t)))
                            / float(np.median(np.diff(used_t))))))


def select_ground_truth(root: RZDGRoot, scene: str, frame_ids, all_gt: bool = False):
    """The scene's surveyed objects seen in at least one of ``frame_ids`` (by ``track_0`` ids),
    every surveyed object with ``all_gt`` or when no frame has ``track_0``; None if the scene
    has no ``geo_gt`` file.  Returns (objects, note)."""
    surveyed = root.geo_gt(scene)
    if surveyed is None:
        return None, f'scene {scene}: no geo_gt/{scene}.txt, not evaluated'
    if all_gt:
        return surveyed, None
    seen, any_track = set(), False
    for frame_id in frame_ids:
        if not root.path(frame_id, 'track_0').is_file():
            continue
        any_track = True
        n = len(root.labels(frame_id)) if root.has_labels(frame_id) else None
        seen.update(int(i) for i in root.track_ids(frame_id, n) if i >= 0)
    if not any_track:
        return surveyed, (f'scene {scene}: no track_0 files, evaluating against all '
                          f'{len(surveyed)} surveyed objects')
    return [g for g in surveyed if g.object_id in seen], None


def frame_objects(root: RZDGRoot, frame_id: str, pred_dir=None,
                  detections: dict | None = None) -> list:
    """A key frame's boxes as LabelObjects: ``detections[frame_id]`` (in memory), else
    ``<pred_dir>/<frame>.txt`` (with scores), else the frame's labels."""
    if detections is not None:
        return detections[frame_id]
    if pred_dir:
        return read_label(Path(pred_dir) / f'{frame_id}.txt', with_score=True)
    return root.labels(frame_id)


def read_scene(root: RZDGRoot, scene: str, frame_ids, pred_dir=None,
               detections: dict | None = None, all_gt: bool = False) -> SceneData:
    """A scene's key frames: calib, recorded pose, boxes (:func:`frame_objects`, the ignored
    class dropped), and its ground truth (:func:`select_ground_truth`)."""
    seq = root.scenes()[scene]
    stamp = dict(zip(seq.frame_ids, seq.timestamps_s))
    frames, from_labels = [], pred_dir is None and detections is None
    for frame_id in frame_ids:
        every = frame_objects(root, frame_id, pred_dir, detections)
        keep = [i for i, o in enumerate(every) if o.cls != IGNORE_CLASS]
        objs = [every[i] for i in keep]
        ids = occluded = None
        if from_labels:
            track = root.track_ids(frame_id, len(every))
            ids = track[keep] if track is not None else np.full(len(keep), -1, dtype=np.int64)
            occluded = np.array([o.occluded for o in objs], dtype=np.int64)
        frames.append(FrameData(
            frame_id, float(stamp[frame_id]), root.calib(frame_id), root.pose(frame_id),
            np.array([o.box_cam for o in objs]).reshape(-1, 7),
            np.array([o.cls for o in objs], dtype=object),
            np.array([1.0 if o.score is None else o.score for o in objs]), ids, occluded))
    gt, note = select_ground_truth(root, scene, frame_ids, all_gt)
    return SceneData(scene, frames, gt, [note] if note else [],
                     sweeps_per_key_frame(root, scene, frame_ids))
