"""Geo-localization benchmarks' shared steps: load a split's scenes (labels or a detector's
predictions, with simulated noise), score a geo config on them, and the validation of a
measured detector-error model against the detector it was measured from."""
from __future__ import annotations

from dataclasses import replace

import numpy as np

from rzdg.format import RZDGRoot
from rzdg.datasets.scenes import scene_key_frames
from rzdg.geo.config import DEFAULT_CONFIG, load_geoloc_config
from rzdg.geo.metrics import evaluate
from rzdg.geo.pipeline import load_scene, localize_scene
from rzdg.geo.poses import HeadingParams
from rzdg.sim.noise import NoiseConfig

# --validate-noise: the default pipeline and the paper's fusions in it
VALIDATION_PIPELINES = {'default': {}, 'lf': dict(fusion='lf'), 'wa': dict(fusion='wa')}
VALIDATION_BAR_F1 = 0.05


def load_all(root, split: str, noise, headings=None, pred_dir=None, sweeps: bool = False) -> list:
    """Every scene of a split with its key frames' boxes: labels, or ``pred_dir``'s files
    (``sweeps``: of every sweep that has one); ``headings``: a geo config's section (None: raw
    headings)."""
    data = RZDGRoot(root)
    return [load_scene(data, s, f, pred_dir, noise=noise,
                       headings=HeadingParams.from_dict(headings))
            for s, f in scene_key_frames(data, split, pred_dir, sweeps=sweeps).items()]


def labels_of_prediction_frames(root, split: str, pred_dir, noise, headings) -> list:
    """The GT boxes (labels, with ``noise``) of the key frames that have a prediction file."""
    data = RZDGRoot(root)
    return [load_scene(data, s, f, None, noise=noise, headings=HeadingParams.from_dict(headings))
            for s, f in scene_key_frames(data, split, pred_dir).items()]


def f1_row(r: dict) -> dict:
    return {**{k: r[k] for k in ('precision', 'recall', 'f1', 'tp', 'fp', 'fn')},
            'per_class_f1': {c: m['f1'] for c, m in r['per_class'].items()}}


def validate_noise(root, split: str, pred_dir, spec, seeds=range(5),
                   pipelines=VALIDATION_PIPELINES, bar_f1: float = VALIDATION_BAR_F1) -> dict:
    """Is a measured detector model (``spec``, e.g. ``pointpillars``) as hard for
    geo-localization as the detector it was measured from? Per pipeline, on the key frames of
    ``pred_dir``: the predictions' F1 @ 1 m, that of the GT boxes with the modelled noise per
    seed and their mean, the gap and whether it is within ``bar_f1``, and the noise-free GT
    boxes' F1 (``tools/benchmark_geo.py --validate-noise``)."""
    noise = NoiseConfig.parse(spec)
    if noise is None or not noise.detector_errors:
        raise ValueError(f'--validate-noise needs a measured detector model (detector_errors, '
                         f'e.g. pointpillars), got {spec!r}')
    base = load_geoloc_config(DEFAULT_CONFIG)
    headings = base['headings']
    real_scenes = load_all(root, split, None, headings, pred_dir)
    gt_scenes = labels_of_prediction_frames(root, split, pred_dir, None, headings)
    simulated = {seed: labels_of_prediction_frames(root, split, pred_dir,
                                                   replace(noise, seed=seed), headings)
                 for seed in seeds}
    rows = {}
    for name, overrides in pipelines.items():
        cfg = load_geoloc_config(base, **overrides)
        real = f1_row(score(real_scenes, cfg))
        sims = {seed: f1_row(score(scenes, cfg)) for seed, scenes in simulated.items()}
        f1 = np.array([r['f1'] for r in sims.values()])
        classes = real['per_class_f1']
        rows[name] = dict(
            fusion=cfg['fusion']['method'], predictions=real,
            simulated=dict(
                f1_mean=float(f1.mean()), f1_std=float(f1.std()),
                precision_mean=float(np.mean([r['precision'] for r in sims.values()])),
                recall_mean=float(np.mean([r['recall'] for r in sims.values()])),
                per_class_f1_mean={c: float(np.mean([r['per_class_f1'].get(c, 0.0)
                                                     for r in sims.values()]))
                                   for c in classes},
                per_seed={str(seed): r for seed, r in sims.items()}),
            gt_boxes_f1=score(gt_scenes, cfg)['f1'],
            f1_gap=float(f1.mean() - real['f1']),
            within_bar=bool(abs(f1.mean() - real['f1']) <= bar_f1))
    return dict(noise=noise.as_dict(), seeds=list(seeds), bar_f1=bar_f1,
                num_frames=sum(len(s.frames) for s in real_scenes), pipelines=rows)


def score(scenes, config: dict, threshold_m=1.0) -> dict:
    """Geo-localize loaded scenes with a config and evaluate them (:func:`evaluate`)."""
    preds = {s.scene: localize_scene(s, config) for s in scenes}
    return evaluate(preds, {s.scene: s.gt for s in scenes}, threshold_m)
