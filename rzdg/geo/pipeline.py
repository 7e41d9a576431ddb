"""The RZDG geo-localization pipeline: per-frame 3D boxes -> tracker -> one fused position per
tracklet -> confidence (objects confirmed by evidence) -> WGS84 -> evaluation against surveyed
objects.

:func:`run_geoloc` is the whole thing (``tools/geoloc.py``, ``RZDGGeoMetric`` and
``make demo`` call it); :func:`load_scene` (reading by :mod:`rzdg.datasets.scenes`, simulated
noise from the caller, e.g. :class:`rzdg.sim.noise.NoiseConfig`), :func:`track_scene`,
:func:`fuse_scene` (together :func:`localize_scene`) and :func:`evaluate` are its steps (the
benchmark times them).  Needs numpy / scipy / filterpy / pyproj / shapely only; neither the
simulator nor OpenCV is imported.
"""
from __future__ import annotations

import logging
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from rzdg.format import RZDGRoot
from rzdg.datasets.scenes import SceneData, read_scene, scene_key_frames
from rzdg.geo.confidence import combine, confirmed, consistency, in_fov, visibility_ratio
from rzdg.geo.config import confidence_params, fusion_params, load_geoloc_config
from rzdg.geo.exact import SceneFrame
from rzdg.geo.fusion import (FUSIONS, TRANSFORMS, SceneObservations, fuse_tracklet,
                             observation_enu, observation_sigma_m)
from rzdg.geo.merge import MergeParams, merge_tracklets
from rzdg.geo.metrics import evaluate_scene, summarize
from rzdg.geo.poses import HeadingParams, correct_headings
from rzdg.tracking.config import load_tracker_config
from rzdg.tracking.tracker import RZDGTracker

logger = logging.getLogger(__name__)


@dataclass
class GeoPrediction:
    """One localized object (a fused tracklet); ``confidence`` and its terms
    ``visibility`` / ``consistency`` (over ``visible_frames``) from :mod:`rzdg.geo.confidence`."""

    scene: str
    track_id: int
    cls: str
    lat_deg: float
    lon_deg: float
    alt_m: float | None
    score: float
    num_observations: int
    sigma_m: float
    first_frame: str
    last_frame: str
    min_range_m: float
    confidence: float
    visibility: float
    consistency: float
    visible_frames: int
    matched_gt_id: int | None = None
    error_m: float | None = None

    def properties(self) -> dict:
        return {'scene': self.scene, 'track_id': self.track_id, 'class': self.cls,
                'lat_deg': self.lat_deg, 'lon_deg': self.lon_deg, 'alt_m': self.alt_m,
                'score': round(self.score, 4), 'num_observations': self.num_observations,
                'sigma_m': round(self.sigma_m, 4), 'first_frame': self.first_frame,
                'last_frame': self.last_frame, 'min_range_m': round(self.min_range_m, 2),
                'confidence': round(self.confidence, 4), 'visibility': round(self.visibility, 4),
                'consistency': round(self.consistency, 4), 'visible_frames': self.visible_frames,
                'matched_gt_id': self.matched_gt_id,
                'error_m': None if self.error_m is None else round(self.error_m, 4)}


def scene_poses(root: RZDGRoot, scene: str, frame_ids, noise=None,
                headings: HeadingParams = HeadingParams()) -> dict:
    """``{frame id: Pose}`` of the key frames, with ``noise``'s GNSS/INS noise if given, headings
    corrected (:mod:`rzdg.geo.poses`: bias against the course over ground, smoothing) over
    every frame of the sequence."""
    seq = root.scenes()[scene]
    ids = list(seq.frame_ids) if headings.uses_sequence else list(frame_ids)
    poses = [root.pose(f) for f in ids]
    if noise is not None:
        poses = noise.perturb_poses(poses, ids)
    if headings.uses_sequence:
        poses = correct_headings(poses, seq.timestamps_s, headings)
    return dict(zip(ids, poses))


def load_scene(root: RZDGRoot, scene: str, frame_ids, pred_dir=None,
               noise=None, all_gt: bool = False,
               headings: HeadingParams = HeadingParams(),
               detections: dict | None = None) -> SceneData:
    """A scene as :func:`rzdg.datasets.scenes.read_scene` reads it, perturbed by ``noise`` (the
    caller's, e.g. a :class:`rzdg.sim.noise.NoiseConfig`: its ``perturb_detections(scene)``
    on the boxes, its ``perturb_poses(poses, frame_ids)`` on the GNSS/INS readings), and the
    heading correction (the geo config's ``headings``, :class:`~rzdg.geo.poses.HeadingParams`)
    applied."""
    data = read_scene(root, scene, frame_ids, pred_dir, detections, all_gt)
    if noise is not None:
        noise.perturb_detections(data)
    poses = scene_poses(root, scene, frame_ids, noise, headings)
    for frame in data.frames:
        frame.pose = poses[frame.frame_id]
    return data


def scene_noise(noise):
    """The perturbation a caller gave: None, an object with ``perturb_detections`` /
    ``perturb_poses`` / ``as_dict`` (:class:`rzdg.sim.noise.NoiseConfig`), or a spec string or
    dict, parsed by :mod:`rzdg.sim.noise` (imported only then: the geo pipeline itself does not
    depend on the simulator)."""
    if noise is None or hasattr(noise, 'perturb_detections'):
        return noise
    from rzdg.sim.noise import NoiseConfig
    return NoiseConfig.parse(noise)


# ---------------------------------------------------------------- localization
def _scene_boxes(scene: SceneData, geo: SceneFrame, world: bool):
    """All detections of a scene, flattened: frame index, camera-rect bottom centre, tracking
    boxes ``(x, y, z, l, w, h, yaw)`` (LiDAR frame of their frame, or scene ENU), ranges."""
    counts = [len(f.boxes_cam) for f in scene.frames]
    frame_idx = np.repeat(np.arange(len(counts)), counts)
    cam = np.vstack([f.boxes_cam for f in scene.frames]) if sum(counts) else np.zeros((0, 7))
    if world:
        mats = geo.rect_to_enu[frame_idx]
    else:
        # camera-rect -> LiDAR of each frame: rect_to_enu minus the pose part
        mats = (np.linalg.inv(geo.lidar_to_enu) @ geo.rect_to_enu)[frame_idx]
    rot, trans = mats[:, :3, :3], mats[:, :3, 3]
    centre = np.einsum('kij,kj->ki', rot, cam[:, :3]) + trans
    # box heading (length axis) in camera-rect is (cos ry, 0, -sin ry)
    heading = np.stack([np.cos(cam[:, 6]), np.zeros(len(cam)), -np.sin(cam[:, 6])], axis=1)
    heading = np.einsum('kij,kj->ki', rot, heading)
    yaw = np.arctan2(heading[:, 1], heading[:, 0])
    boxes = np.column_stack([centre, cam[:, 5], cam[:, 4], cam[:, 3], yaw])
    ranges = np.hypot(cam[:, 0], cam[:, 2])
    return frame_idx, cam[:, :3], boxes, ranges


def tracking_frame_motion(geo: SceneFrame, world: bool) -> np.ndarray:
    """(N, 4, 4): each key frame's tracking frame from the previous one's, what the tracker's
    ego-motion compensation applies: the ego motion between the frames' LiDAR frames from the
    poses (tracking frame ``sensor``), the identity in the scene's ENU frame (``world``)."""
    return np.tile(np.eye(4), (len(geo), 1, 1)) if world else geo.lidar_motion()


@dataclass
class SceneTracks:
    """A scene after tracking (:func:`track_scene`), what fusion needs: the scene, its frames'
    geometry, every detection flattened (frame index, camera-rect bottom centre, range, score)
    and the tracklets, which index those detections through ``det_ids`` (``geo`` is None for a
    scene without frames)."""

    scene: SceneData
    geo: SceneFrame
    frame_idx: np.ndarray
    rect: np.ndarray
    ranges: np.ndarray
    scores: np.ndarray
    tracklets: list


def tracker_inputs(scene: SceneData, config: dict) -> tuple[SceneFrame, dict, list[dict]]:
    """The scene's geometry, its detections flattened (``frame_idx``, ``rect``, ``ranges``,
    ``scores``) and the per-frame inputs of :meth:`RZDGTracker.track` in the config's tracking
    frame (LiDAR of each frame with the ego motion, or the scene's ENU frame)."""
    world = config['transform']['tracking_frame'] == 'world'
    geo = SceneFrame([f.pose for f in scene.frames], [f.calib for f in scene.frames])
    frame_idx, rect, boxes, ranges = _scene_boxes(scene, geo, world)
    classes = np.concatenate([f.classes for f in scene.frames]) if len(boxes) else \
        np.zeros(0, dtype=object)
    scores = np.concatenate([f.scores for f in scene.frames]) if len(boxes) else np.zeros(0)
    motion = tracking_frame_motion(geo, world)
    starts = np.searchsorted(frame_idx, np.arange(len(scene.frames) + 1))
    frames = [dict(boxes=boxes[a:b], classes=classes[a:b], scores=scores[a:b],
                   det_ids=np.arange(a, b), ranges=ranges[a:b], timestamp=fr.timestamp_s,
                   ego_motion=motion[i])
              for i, (a, b, fr) in enumerate(zip(starts[:-1], starts[1:], scene.frames))]
    flat = dict(frame_idx=frame_idx, rect=rect, ranges=ranges, scores=scores)
    return geo, flat, frames


def track_scene(scene: SceneData, config: dict | None = None) -> SceneTracks:
    """Track a scene's boxes with the config's tracker (the first stage of
    :func:`localize_scene`)."""
    config = load_geoloc_config(config)
    if not scene.frames:
        empty = np.zeros(0)
        return SceneTracks(scene, None, empty.astype(np.int64), np.zeros((0, 3)), empty, empty,
                           [])
    geo, flat, frames = tracker_inputs(scene, config)
    tracklets = RZDGTracker.from_config(config['tracker']).track(frames)
    return SceneTracks(scene, geo, tracklets=tracklets, **flat)


def fuse_scene(tracks: SceneTracks, config: dict | None = None,
               confirm: bool = True) -> list[GeoPrediction]:
    """Fuse every tracklet of a tracked scene into one position, merge the tracklets of one
    static object, weigh each object's evidence and place it in WGS84 (the second stage of
    :func:`localize_scene`); ``confirm``: drop the objects below the config's
    ``confidence.min_confidence``."""
    config = load_geoloc_config(config)
    fusion, transform = config['fusion']['method'], config['transform']['method']
    scene, geo, tracklets = tracks.scene, tracks.geo, tracks.tracklets
    if not tracklets:
        return []
    params = fusion_params(config)
    frame_idx, ranges = tracks.frame_idx, tracks.ranges
    obs = SceneObservations(frame_idx, tracks.rect,
                            observation_enu(geo, frame_idx, tracks.rect, transform), ranges,
                            tracks.scores)

    def fuse(t):
        return fuse_tracklet(t.det_ids, obs, geo, fusion, transform, params)

    fused = [fuse(t) for t in tracklets]
    merge = MergeParams.from_dict(config['merge'])
    if merge is not None:
        tracklets, fused = merge_tracklets(tracklets, fused, fuse, merge, len(scene.frames))
    positions = np.array([p for p, _ in fused])
    evidence = confidence_params(config)
    visible = in_fov(geo.lidar_to_enu, positions, evidence.fov)
    lat, lon, alt = geo.to_wgs84(positions)
    out = []
    for k, (t, (pos, sigma), la, lo, h) in enumerate(zip(tracklets, fused, lat, lon, alt)):
        fidx = frame_idx[t.det_ids]
        terms = dict(score=float(np.mean(t.scores)))
        terms['visibility'], num_visible = visibility_ratio(fidx, visible[:, k])
        terms['consistency'] = consistency(
            obs.enu[t.det_ids], pos, observation_sigma_m(ranges[t.det_ids], params),
            evidence.class_value(evidence.size_m, t.cls, 'size_m'))
        out.append(GeoPrediction(
            scene.scene, int(t.track_id), t.cls, float(la), float(lo),
            None if transform != 'exact' else float(h), terms['score'], len(t),
            sigma, scene.frames[fidx[0]].frame_id, scene.frames[fidx[-1]].frame_id,
            float(ranges[t.det_ids].min()), combine(terms, evidence.weights),
            terms['visibility'], terms['consistency'], num_visible))
    return confirmed(out, evidence) if confirm else out


def localize_scene(scene: SceneData, config: dict | None = None,
                   confirm: bool = True) -> list[GeoPrediction]:
    """Track a scene's boxes, fuse every tracklet, weigh its evidence and place it in WGS84, as
    the geo config (:func:`rzdg.geo.config.load_geoloc_config`; None: the default) says:
    :func:`track_scene`, then :func:`fuse_scene`. ``confirm``: drop the objects below the
    config's ``confidence.min_confidence`` (False: keep all, e.g. to sweep that threshold)."""
    config = load_geoloc_config(config)
    fusion, transform = config['fusion']['method'], config['transform']['method']
    if fusion not in FUSIONS:
        raise ValueError(f'unknown fusion {fusion!r}; expected one of {FUSIONS}')
    if transform not in TRANSFORMS:
        raise ValueError(f'unknown transform {transform!r}; expected one of {TRANSFORMS}')
    if not scene.frames:
        return []
    return fuse_scene(track_scene(scene, config), config, confirm)


# ---------------------------------------------------------------- evaluation
def evaluate(predictions: dict, ground_truth: dict, threshold_m: float = 1.0,
             matcher: str = 'hungarian', class_agnostic: bool = False) -> dict:
    """``{scene: [GeoPrediction]}`` vs ``{scene: [GeoObject]}`` (scenes without ground truth
    are left out) -> metrics; also fills each prediction's ``matched_gt_id`` / ``error_m``."""
    per_scene = {}
    for scene, gts in ground_truth.items():
        if gts is None:
            continue
        preds = predictions.get(scene, [])
        matches = evaluate_scene(preds, gts, threshold_m, matcher, class_agnostic)
        for p, g, d in matches:
            preds[p].matched_gt_id, preds[p].error_m = gts[g].object_id, d
        per_scene[scene] = (preds, gts, matches)
    return summarize(per_scene, threshold_m)


@dataclass
class GeoRun:
    """One split's geo-localization in memory, what every output is written from:
    ``results`` (:func:`run_geoloc`'s dict), the published ``predictions`` in scene order,
    ``ground_truth`` (``{scene: [GeoObject] | None}``) and ``trajectories`` (``{scene: (M, 2)
    lat/lon of the key frames}``)."""

    results: dict
    predictions: list[GeoPrediction]
    ground_truth: dict
    trajectories: dict


def run_geoloc(root, split: str = 'val', boxes: str = 'gt', pred_dir=None, config=None,
               fusion: str | None = None, transform: str | None = None,
               frame: str | None = None, tracker_cfg=None, threshold_m: float = 1.0,
               all_gt: bool = False, noise=None, matcher: str = 'hungarian',
               class_agnostic: bool = False, heading_q: float | None = None, out=None,
               geojson=None, plot=None, zone_link_m: float = 15.0, zone_buffer_m: float = 1.0,
               progress: bool = True, detections: dict | None = None, wzdx=None,
               wzdx_devices=None, wzdx_options=None) -> dict:
    """Geo-localize a split of a dataset, evaluate it and write the outputs asked for
    (:func:`write_geo_outputs`); returns the results dict of :func:`geolocalize_split`."""
    run = geolocalize_split(root, split, boxes, pred_dir, config, fusion, transform, frame,
                            tracker_cfg, threshold_m, all_gt, noise, matcher, class_agnostic,
                            heading_q, progress, detections)
    write_geo_outputs(run, out=out, geojson=geojson, plot=plot, wzdx=wzdx,
                      wzdx_devices=wzdx_devices, wzdx_options=wzdx_options,
                      zone_link_m=zone_link_m, zone_buffer_m=zone_buffer_m)
    return run.results


def geolocalize_split(root, split: str = 'val', boxes: str = 'gt', pred_dir=None, config=None,
                      fusion: str | None = None, transform: str | None = None,
                      frame: str | None = None, tracker_cfg=None, threshold_m: float = 1.0,
                      all_gt: bool = False, noise=None, matcher: str = 'hungarian',
                      class_agnostic: bool = False, heading_q: float | None = None,
                      progress: bool = True, detections: dict | None = None) -> GeoRun:
    """Geo-localize a split of a dataset and evaluate it, in memory.

    ``boxes='gt'`` uses the labels, ``boxes='pred'`` (or just ``pred_dir``) the KITTI-format
    predictions ``<pred_dir>/<frame>.txt``, ``detections`` the same in memory
    (``{frame id: [LabelObject with score]}``, as RZDGGeoMetric passes them); ``noise`` (spec
    string, dict or :class:`NoiseConfig`) perturbs them.  ``config``: a geo-localization config
    (``configs/geoloc/*.py`` path or dict; None: ``default.py``); ``fusion``, ``transform``,
    ``frame`` (tracking frame), ``tracker_cfg`` (the ``tracker`` section, a dict or a config
    path) and ``heading_q`` (:mod:`rzdg.geo.poses`; 0: raw, as the paper) override it.
    The run's ``results`` dict holds ``precision``, ``recall``, ``f1``, ``tp``, ``fp``, ``fn``,
    ``mean_error_m``, ``threshold_m``, ``per_class``, ``per_scene``, ``objects`` (each with
    its confidence), ``num_unconfirmed`` (objects below ``min_confidence``, neither published
    nor evaluated), ...
    """
    from tqdm import tqdm

    if pred_dir is not None or detections is not None:
        boxes = 'pred'
    if boxes not in ('gt', 'pred'):
        raise ValueError(f"boxes must be 'gt' or 'pred', got {boxes!r}")
    if pred_dir is not None and detections is not None:
        raise ValueError('give pred_dir or detections, not both')
    if boxes == 'pred' and pred_dir is None and detections is None:
        raise ValueError("boxes='pred' needs pred_dir or detections")
    if pred_dir is not None and not Path(pred_dir).is_dir():
        raise FileNotFoundError(f'{pred_dir}: prediction folder not found')
    noise_cfg = scene_noise(noise)
    cfg = load_geoloc_config(
        config, fusion=fusion, transform=transform, frame=frame, heading_q=heading_q,
        tracker=None if tracker_cfg is None else load_tracker_config(tracker_cfg))
    headings = HeadingParams.from_dict(cfg['headings'])
    data = RZDGRoot(root)
    scenes = scene_key_frames(data, split, pred_dir, detections)
    if not scenes:
        logger.warning('no key frames with %s in split %r of %s',
                       'labels' if boxes == 'gt' else 'predictions', split, root)
    evidence = confidence_params(cfg)
    predictions, ground_truth, trajectories, num_frames, num_unconfirmed = {}, {}, {}, 0, 0
    for scene, frame_ids in tqdm(scenes.items(), desc='geo-localization', unit='scene',
                                 disable=not progress):
        data_scene = load_scene(data, scene, frame_ids, pred_dir, noise_cfg, all_gt,
                                headings, detections)
        for note in data_scene.notes:
            logger.info(note)
        num_frames += len(frame_ids)
        candidates = localize_scene(data_scene, cfg, confirm=False)
        predictions[scene] = confirmed(candidates, evidence)
        num_unconfirmed += len(candidates) - len(predictions[scene])
        ground_truth[scene] = data_scene.gt
        trajectories[scene] = np.array([[f.pose.lat_deg, f.pose.lon_deg]
                                        for f in data_scene.frames])
    results = evaluate(predictions, ground_truth, threshold_m, matcher, class_agnostic)
    all_preds = [p for s in sorted(predictions) for p in predictions[s]]
    results.update(
        num_scenes=len(scenes), num_evaluated_scenes=len(results['per_scene']),
        num_frames=num_frames, num_predictions=len(all_preds),
        num_unconfirmed=num_unconfirmed, min_confidence=evidence.min_confidence,
        num_gt=sum(len(g) for g in ground_truth.values() if g is not None),
        settings=dict(data=str(root), split=split, boxes=boxes,
                      pred_dir=None if pred_dir is None else str(pred_dir),
                      fusion=cfg['fusion']['method'], transform=cfg['transform']['method'],
                      frame=cfg['transform']['tracking_frame'], matcher=matcher,
                      class_agnostic=class_agnostic, all_gt=all_gt,
                      noise=None if noise_cfg is None else noise_cfg.as_dict(),
                      heading_q=headings.smooth_q, config=cfg),
        objects=[p.properties() for p in all_preds])
    return GeoRun(results, all_preds, ground_truth, trajectories)


def write_geo_outputs(run: GeoRun, out=None, geojson=None, plot=None, wzdx=None,
                      wzdx_devices=None, wzdx_options=None, zone_link_m: float = 15.0,
                      zone_buffer_m: float = 1.0):
    """Write, atomically, those outputs of a run given a path: ``out`` (results JSON),
    ``geojson`` (objects, zones, ground truth), ``plot`` (PNG map), ``wzdx`` / ``wzdx_devices``
    (WZDx 4.2 Work Zone / Device Feed, :mod:`rzdg.publish.wzdx`, with ``wzdx_options``).
    Returns the :class:`~rzdg.publish.wzdx.WZDxFeeds` when a feed was asked for."""
    from rzdg.utils.io import atomic_dump_json
    results, preds, threshold_m = run.results, run.predictions, run.results['threshold_m']
    zones, feeds = None, None
    if geojson or plot or wzdx or wzdx_devices:
        from rzdg.geo.zones import build_zones
        zones = build_zones(preds, zone_link_m, zone_buffer_m)
    if wzdx or wzdx_devices:   # built and validated first: a refused feed leaves no output
        from rzdg.publish.wzdx import build_feeds
        feeds = build_feeds(preds, zones, run.trajectories, wzdx_options)
    if out:
        atomic_dump_json(out, results)
    if geojson:
        from rzdg.geo.zones import to_geojson
        gt = {s: g for s, g in run.ground_truth.items() if g is not None}
        atomic_dump_json(geojson, to_geojson(preds, zones, gt))
    if plot:
        from rzdg.geo.plot import plot_map
        plot_map(plot, preds, run.ground_truth, zones, run.trajectories, threshold_m,
                 title=f"F1@{threshold_m:g}m = {results['f1']:.3f}")
    if feeds is not None:
        from rzdg.publish.wzdx import write_feeds
        write_feeds(feeds, wzdx, wzdx_devices)
    return feeds
