"""Tracker of the RZDG pipeline: AB3DMOT-style 3D Kalman tracking of per-frame boxes.

Pure numpy / scipy / shapely. :mod:`rzdg.openmmlab` registers :class:`RZDGTracker` in
mmengine's ``MODELS`` (``dict(type='RZDGTracker', ...)``); nothing here needs it.
"""
from rzdg.tracking.association import cost_matrix, dist_3d, gate_to_cost, iou_3d, match
from rzdg.tracking.config import ClassTrackerConfig, load_tracker_config
from rzdg.tracking.lifecycle import LifeCycle
from rzdg.tracking.motion import KFParams
from rzdg.tracking.tracker import RZDGTracker, Tracklet

__all__ = ['ClassTrackerConfig', 'KFParams', 'LifeCycle', 'RZDGTracker',
           'Tracklet', 'cost_matrix', 'dist_3d', 'gate_to_cost', 'iou_3d', 'load_tracker_config',
           'match']
