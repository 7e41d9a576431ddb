"""The geo benchmark's speed and accuracy parts (``tools/benchmark_geo.py`` sections 1 and 2):
synthetic or simulated drives under the paper's key-frame regimes, frames per CPU second of
the per-scene work and of the tracker alone, and P / R / F1 of every fusion x transform of our
pipeline and the paper's under the noise conditions."""
from __future__ import annotations

import os
import time
from pathlib import Path

import numpy as np

from rzdg.benchmark.geo_eval import load_all, score
from rzdg.geo.config import DEFAULT_CONFIG, PAPER_CONFIG, load_geoloc_config
from rzdg.geo.metrics import format_prf, prf_header
from rzdg.geo.pipeline import localize_scene, tracker_inputs
from rzdg.sim.noise import NoiseConfig
from rzdg.sim.synth import SynthConfig, write_synthetic_dataset
from rzdg.tracking.tracker import RZDGTracker
from rzdg.utils.provenance import git_commit, machine_description
from rzdg.utils.shipped import CHECKOUT as REPO

ACCURACY_KEYS = ('precision', 'recall', 'f1', 'tp', 'fp', 'fn', 'mean_error_m',
                 'median_error_m', 'max_error_m')

# key-frame rates of the paper's data: sim 10 Hz, real 2 Hz (key frames of a 10 Hz drive here)
REGIMES = {
    'sim': dict(frames=100, key_every=1),
    'real': dict(frames=150, key_every=5),
}
CONDITIONS = {
    'gt': None,
    'gt+pose': NoiseConfig.parse('sim_pose'),
    'det+pose': NoiseConfig.parse('detector+sim_pose'),
    'pp+pose': NoiseConfig.parse('pointpillars+sim_pose'),
}
# detection densities of the speed test: synthetic drives with denser or sparser roadwork
DENSITIES = {
    '~6 det/frame': dict(beacon_spacing_m=14.0, barrier_runs=2),
    '~10 det/frame': dict(beacon_spacing_m=8.0, barrier_runs=3),
}
# ours, and the paper's pipeline (configs/geoloc/); the sweeps override fusion and transform
PIPELINES = {'default': DEFAULT_CONFIG, 'paper': PAPER_CONFIG}


def synth_dataset(folder, regime: str, scenes: int, seed: int, **overrides) -> Path:
    """Scenes of rzdg.sim.synth (geometry only), noise-free poses."""
    reg = REGIMES[regime]
    cfg = SynthConfig(num_scenes=scenes, seed=seed, splits=('val',),
                      frames_per_scene=reg['frames'] // reg['key_every'],
                      key_every=reg['key_every'], frame_dt_s=0.1, **overrides)
    root = Path(folder) / f'synth_{regime}_{seed}'
    write_synthetic_dataset(root, cfg)
    return root


def sim_dataset(folder, regime: str, scenes: int, seed: int) -> Path:
    """Scenes of the simulator rzdg.sim with noise-free poses (the noise comes at loading);
    small LiDAR and images, which geo-localization does not read."""
    import rzdg.sim as sim
    root = Path(folder) / f'sim_{regime}_{seed}'
    sim.generate_dataset(root, preset='full', scenes=scenes, seed=seed, gps_noise_m=0.0,
                         heading_noise_deg=0.0, lidar_beams=8, lidar_columns=128,
                         image_width=320, image_height=180, progress=False, **REGIMES[regime])
    return root


def _best_of(work, repeats: int):
    cpu = wall = float('inf')
    for _ in range(repeats):
        c0, w0 = time.process_time(), time.perf_counter()
        work()
        cpu = min(cpu, time.process_time() - c0)
        wall = min(wall, time.perf_counter() - w0)
    return cpu, wall


def speed(scenes, config: dict, repeats: int = 5) -> dict:
    """Best of ``repeats`` passes over all scenes: frames per CPU second and per wall second of
    ``localize_scene`` (tracking + fusion + transform), and of the tracker alone."""
    frames = sum(len(s.frames) for s in scenes)
    objects = sum(len(f.boxes_cam) for s in scenes for f in s.frames)
    cpu, wall = _best_of(lambda: [localize_scene(s, config) for s in scenes], repeats)
    inputs = [tracker_inputs(s, config)[2] for s in scenes]
    trk = RZDGTracker.from_config(config['tracker'])
    trk_cpu, _ = _best_of(lambda: [trk.track(seq) for seq in inputs], repeats)
    return dict(frames_per_cpu_s=frames / cpu, frames_per_wall_s=frames / wall,
                tracker_frames_per_cpu_s=frames / trk_cpu,
                objects_per_frame=objects / max(frames, 1), frames=frames)


def pin_one_core():
    """Run on one core (the first this process may use), where the OS allows it."""
    if hasattr(os, 'sched_setaffinity'):
        os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})


def speed_report(tmp, seed: int, pipelines=tuple(PIPELINES), scenes: int = 4,
                 repeats: int = 5) -> dict:
    """Speed of the pipelines at each density of :data:`DENSITIES` (noisy detections and
    poses, default heading smoothing), with where and how it was measured."""
    pin_one_core()
    rows = []
    for label, overrides in DENSITIES.items():
        root = synth_dataset(tmp, 'sim', scenes, seed + 1, **overrides)
        default = load_geoloc_config(DEFAULT_CONFIG)
        data = load_all(root, 'all', CONDITIONS['det+pose'], default['headings'])
        fusion, transform = default['fusion']['method'], default['transform']['method']
        for name in pipelines:
            config = load_geoloc_config(PIPELINES[name], fusion=fusion, transform=transform)
            r = speed(data, config, repeats)
            rows.append(dict(density=label, pipeline=name, fusion=fusion, transform=transform,
                             **r))
            print(f"{label:14s} {name:8s} {r['objects_per_frame']:5.1f} det/frame: "
                  f"{r['frames_per_cpu_s']:7.0f} frames per CPU s (tracker alone "
                  f"{r['tracker_frames_per_cpu_s']:.0f}; {r['frames_per_wall_s']:.0f} per "
                  f"wall s)", flush=True)
    return dict(machine=machine_description(), commit=git_commit(REPO),
                numpy=np.__version__, seed=seed + 1, scenes=scenes, noise='detector+sim_pose',
                timing=f'time.process_time, process pinned to one core, OMP/MKL/OpenBLAS 1 '
                       f'thread, best of {repeats} passes over {scenes} synthetic scenes x 100 '
                       f'key frames',
                rows=rows)


def fmt(r) -> str:
    return format_prf(r, ('mean_error_m', 'max_error_m'))


def accuracy_report(datasets: dict, split: str, conditions, pipelines, fusions,
                    transforms) -> dict:
    """``{dataset/condition/pipeline/fusion/transform: P / R / F1 and errors}`` of every
    combination, printed as it goes, plus each dataset's noise-free closure at 0.1 m."""
    out = {}
    for dname, root in datasets.items():
        configs = {name: load_geoloc_config(path) for name, path in PIPELINES.items()}
        for cond in conditions:
            loaded = {name: load_all(root, split, CONDITIONS[cond], cfg['headings'])
                      for name, cfg in configs.items()}
            _print_condition(dname, cond, loaded['default'])
            for name in pipelines:
                for fusion in fusions:
                    for transform in transforms:
                        r = score(loaded[name], load_geoloc_config(
                            configs[name], fusion=fusion, transform=transform))
                        out[f'{dname}/{cond}/{name}/{fusion}/{transform}'] = {
                            k: r[k] for k in ACCURACY_KEYS}
                        print(f'{name:8s} {fusion:8s} {transform:12s} {fmt(r)}')
            if cond == 'gt':
                r = score(loaded['default'], configs['default'], 0.1)
                out[f'{dname}/gt/default@0.1m'] = {
                    k: r[k] for k in ('precision', 'recall', 'f1', 'tp', 'fp', 'fn',
                                      'max_error_m')}
                print(f'default at 0.1 m (noise-free closure): {fmt(r)}')
    return out


def _print_condition(dname: str, cond: str, scenes):
    n_gt = sum(len(s.gt or []) for s in scenes)
    n_fr = sum(len(s.frames) for s in scenes)
    print(f'\n== {dname}: {cond} ({len(scenes)} scenes, {n_fr} key frames, '
          f'{n_gt} surveyed objects seen), threshold 1 m')
    print(f"{'pipeline':8s} {'fusion':8s} {'transform':12s} "
          f"{prf_header(('mean_error_m', 'max_error_m'))}")
