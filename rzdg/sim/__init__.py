"""RZDG-Sim: a light synthetic generator of RZDG-format data (LiDAR, camera, GNSS/INS, labels).

``generate_dataset(out, preset='small', scenes=2, frames=4, seed=0, ...)`` writes a dataset;
``build_scene`` / ``render_frame`` give the ground truth behind the files (for tests).
Names load their module on first use, so ``rzdg.sim.noise`` alone does not import OpenCV.
"""
from rzdg.utils.lazy import lazy_getattr

_HOMES = {'SimConfig': 'config', 'Scene': 'generator', 'build_scene': 'generator',
          'generate_dataset': 'generator', 'make_rig': 'generator',
          'render_frame': 'generator', 'split_scenes': 'generator'}
__all__ = list(_HOMES)

__getattr__ = lazy_getattr(__name__, _HOMES)
