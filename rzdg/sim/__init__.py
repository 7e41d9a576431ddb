"""RZDG-Sim: a light synthetic generator of RZDG-format data (LiDAR, camera, GNSS/INS, labels).

``generate_dataset(out, preset='small', scenes=2, frames=4, seed=0, ...)`` writes a dataset;
``build_scene`` / ``render_frame`` give the ground truth behind the files (for tests).
"""
from rzdg.sim.config import SimConfig
from rzdg.sim.generator import (Scene, build_scene, generate_dataset, make_rig, render_frame,
                                split_scenes)

__all__ = ['SimConfig', 'Scene', 'build_scene', 'generate_dataset', 'make_rig', 'render_frame',
           'split_scenes']
