#!/usr/bin/env python
"""Benchmark of the geo-localization pipeline on synthetic scenes (no GPU, no torch needed).

1. Speed: frames/s of tracking + fusion + transform (``localize_scene``, data in memory) on
   one core at about 10 objects per frame (CPU time, so other load on the machine does not
   count; wall time too).
2. Accuracy: precision / recall / F1 at 1 m of every fusion x transform combination, for the
   default pipeline (world-frame tracker, smoothed headings) and the paper's (sensor-frame
   AB3DMOT settings, raw headings), under three conditions: GT boxes with exact poses, GT boxes
   with the paper's simulated GNSS/INS noise (20 mm, 2 degrees heading, white), and simulated
   detector noise on top; at 10 Hz key frames (the paper's sim) and 2 Hz (its real data).

Scenes come from the simulator :mod:`rzdg.sim` (default when installed; generated noise-free,
the noise is added when loading) or from :mod:`rzdg.geo.synth` (``--source synth``), seeded
with ``--seed`` (default 1000, not a seed the defaults were tuned on: the scenes are unseen),
or from an existing dataset (``--data ROOT --split val``, its own poses).

    python tools/benchmark_geo.py [--source sim|synth] [--regime sim|real|both] [--scenes 8]
        [--seed 1000] [--data ROOT --split val] [--json out.json]
"""
from __future__ import annotations

import os

for _var in ('OMP_NUM_THREADS', 'OPENBLAS_NUM_THREADS', 'MKL_NUM_THREADS'):
    os.environ.setdefault(_var, '1')  # one core: set before numpy loads

import argparse  # noqa: E402
import importlib.util  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from rzdg.datasets.readers import RZDGRoot  # noqa: E402
from rzdg.geo.fusion import FUSIONS, TRANSFORMS  # noqa: E402
from rzdg.geo.noise import PRESETS, NoiseConfig  # noqa: E402
from rzdg.geo.pipeline import (DEFAULT_FUSION, DEFAULT_TRANSFORM, evaluate,  # noqa: E402
                               load_scene, localize_scene, scene_key_frames)
from rzdg.geo.poses import DEFAULT_HEADING_Q  # noqa: E402
from rzdg.geo.synth import SynthConfig, write_synthetic_dataset  # noqa: E402
from rzdg.tracking.config import DEFAULT_TRACKER, PAPER_TRACKER  # noqa: E402
from rzdg.utils.io import atomic_dump_json  # noqa: E402

# key-frame rates of the paper's data: sim 10 Hz, real 2 Hz (key frames of a 10 Hz drive here)
REGIMES = {
    'sim': dict(frames=100, key_every=1),
    'real': dict(frames=150, key_every=5),
}
CONDITIONS = {
    'gt': None,
    'gt+pose': NoiseConfig.parse('sim_pose'),
    'det+pose': NoiseConfig.parse('detector+sim_pose'),
}
# (tracker config, heading smoothing): ours, and the paper's pipeline
PIPELINES = {'default': (DEFAULT_TRACKER, DEFAULT_HEADING_Q), 'paper': (PAPER_TRACKER, 0.0)}


def synth_dataset(folder, regime: str, scenes: int, seed: int, **overrides) -> Path:
    """Scenes of rzdg.geo.synth (geometry only), noise-free poses."""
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


def load_all(root, split: str, noise, heading_q: float = 0.0) -> list:
    data = RZDGRoot(root)
    return [load_scene(data, s, f, noise=noise, heading_q=heading_q)
            for s, f in scene_key_frames(data, split).items()]


def score(scenes, tracker, fusion, transform, threshold_m=1.0) -> dict:
    preds = {s.scene: localize_scene(s, tracker, fusion, transform) for s in scenes}
    return evaluate(preds, {s.scene: s.gt for s in scenes}, threshold_m)


def speed(scenes, tracker, fusion, transform, repeats: int = 5) -> dict:
    """Best of ``repeats`` passes over all scenes: frames per CPU second and per wall second."""
    frames = sum(len(s.frames) for s in scenes)
    objects = sum(len(f.boxes_cam) for s in scenes for f in s.frames)
    cpu = wall = float('inf')
    for _ in range(repeats):
        c0, w0 = time.process_time(), time.perf_counter()
        for s in scenes:
            localize_scene(s, tracker, fusion, transform)
        cpu = min(cpu, time.process_time() - c0)
        wall = min(wall, time.perf_counter() - w0)
    return dict(frames_per_cpu_s=frames / cpu, frames_per_wall_s=frames / wall,
                objects_per_frame=objects / max(frames, 1), frames=frames)


def fmt(r) -> str:
    err = '-' if r['mean_error_m'] is None else f"{r['mean_error_m']:.3f}"
    mx = '-' if r['max_error_m'] is None else f"{r['max_error_m']:.3f}"
    return (f"{r['precision']:6.3f} {r['recall']:6.3f} {r['f1']:6.3f} {r['tp']:5d} {r['fp']:5d} "
            f"{r['fn']:5d} {err:>7} {mx:>7}")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--source', choices=['sim', 'synth'],
                        help='scene generator (default: rzdg.sim if installed, else synth)')
    parser.add_argument('--regime', choices=[*REGIMES, 'both'], default='both')
    parser.add_argument('--scenes', type=int, default=8)
    parser.add_argument('--seed', type=int, default=1000)
    parser.add_argument('--data', help='an existing RZDG dataset instead of synthetic scenes')
    parser.add_argument('--split', default='val')
    parser.add_argument('--fusions', nargs='+', default=list(FUSIONS), choices=FUSIONS)
    parser.add_argument('--transforms', nargs='+', default=list(TRANSFORMS), choices=TRANSFORMS)
    parser.add_argument('--conditions', nargs='+', default=list(CONDITIONS), choices=CONDITIONS)
    parser.add_argument('--pipelines', nargs='+', default=list(PIPELINES), choices=PIPELINES)
    parser.add_argument('--no-speed', action='store_true')
    parser.add_argument('--json', help='write all numbers here')
    args = parser.parse_args(argv)
    source = args.source
    if source is None:
        source = 'sim' if importlib.util.find_spec('rzdg.sim') is not None else 'synth'
    report = dict(speed={}, accuracy={}, source=source, seed=args.seed, noise_presets=PRESETS)
    with tempfile.TemporaryDirectory(prefix='rzdg_geo_bench_') as tmp:
        if not args.no_speed:
            print('== speed: tracking + fusion + transform, one core, data in memory')
            root = synth_dataset(tmp, 'sim', 4, args.seed + 1, beacon_spacing_m=8.0,
                                 barrier_runs=3)
            scenes = load_all(root, 'all', CONDITIONS['det+pose'], DEFAULT_HEADING_Q)
            for name, (tracker, _) in PIPELINES.items():
                r = speed(scenes, tracker, DEFAULT_FUSION, DEFAULT_TRANSFORM)
                key = f'{name} tracker, {DEFAULT_FUSION}/{DEFAULT_TRANSFORM}'
                report['speed'][key] = r
                print(f"{key:40s} {r['frames_per_cpu_s']:7.0f} frames per CPU s "
                      f"({r['frames_per_wall_s']:.0f} per wall s) at "
                      f"{r['objects_per_frame']:.1f} objects/frame")
        if args.data:
            datasets = {'data': Path(args.data)}
        else:
            make = sim_dataset if source == 'sim' else synth_dataset
            regimes = list(REGIMES) if args.regime == 'both' else [args.regime]
            datasets = {f'{source}-{r}': make(tmp, r, args.scenes, args.seed) for r in regimes}
        split = args.split if args.data else 'all'
        for dname, root in datasets.items():
            for cond in args.conditions:
                loaded = {name: load_all(root, split, CONDITIONS[cond], q)
                          for name, (_, q) in PIPELINES.items()}
                scenes = loaded['default']
                n_gt = sum(len(s.gt or []) for s in scenes)
                n_fr = sum(len(s.frames) for s in scenes)
                print(f'\n== {dname}: {cond} ({len(scenes)} scenes, {n_fr} key frames, '
                      f'{n_gt} surveyed objects seen), threshold 1 m')
                print(f"{'pipeline':8s} {'fusion':8s} {'transform':12s}   prec recall     F1"
                      f"    tp    fp    fn  mean_m   max_m")
                for name in args.pipelines:
                    tracker = PIPELINES[name][0]
                    for fusion in args.fusions:
                        for transform in args.transforms:
                            r = score(loaded[name], tracker, fusion, transform)
                            key = f'{dname}/{cond}/{name}/{fusion}/{transform}'
                            report['accuracy'][key] = {k: r[k] for k in (
                                'precision', 'recall', 'f1', 'tp', 'fp', 'fn', 'mean_error_m',
                                'median_error_m', 'max_error_m')}
                            print(f'{name:8s} {fusion:8s} {transform:12s} {fmt(r)}')
                if cond == 'gt':
                    r = score(scenes, DEFAULT_TRACKER, DEFAULT_FUSION, DEFAULT_TRANSFORM, 0.1)
                    report['accuracy'][f'{dname}/gt/default@0.1m'] = {
                        k: r[k] for k in ('precision', 'recall', 'f1', 'tp', 'fp', 'fn',
                                          'max_error_m')}
                    print(f'default at 0.1 m (noise-free closure): {fmt(r)}')
    if args.json:
        atomic_dump_json(args.json, report)
    return report


if __name__ == '__main__':
    main()
