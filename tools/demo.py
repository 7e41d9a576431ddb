"""The main job on built-in data (``make demo``): synthetic roadwork zones -> geo-localization.

    python tools/demo.py [--out work_dirs/demo] [--scenes 3] [--frames 80] [--seed 2026]
        [--config configs/pointpillars_rzdg_sim.py --checkpoint CKPT]

1. RZDG-Sim writes a small dataset (small sensors, full-size roadwork zones) to ``OUT/data``,
   with the paper's GNSS/INS noise (20 mm, 2 deg heading).
2. The tracker-based geo-localization runs on it with the ground-truth boxes and with
   simulated detector noise (jitter, misses, false positives: ``rzdg/geo/noise.py``), for the
   fusions LF / WA (the paper) / robust (ours) x the paper's and the exact transform, and
   prints one table.
3. The default combination writes ``OUT/results.json``, ``OUT/objects.geojson`` (objects and
   roadwork-zone polygons) and ``OUT/map.png``.
With ``--checkpoint`` the detector of ``--config`` is run first (tools/test.py on the demo
data) and its predictions are geo-localized as well.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from rzdg.geo.pipeline import DEFAULT_FUSION, DEFAULT_TRANSFORM, run_geoloc  # noqa: E402
from rzdg.sim import generate_dataset  # noqa: E402
from rzdg.utils.io import atomic_dump_json  # noqa: E402

FUSIONS = ('lf', 'wa', DEFAULT_FUSION)
TRANSFORMS = ('paper', 'exact')
BOXES = (('GT boxes', None), ('noisy detections', 'detector'))


def parse_args(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    p.add_argument('--out', default='work_dirs/demo')
    p.add_argument('--scenes', type=int, default=3)
    p.add_argument('--frames', type=int, default=80, help='frames per scene (10 Hz)')
    p.add_argument('--seed', type=int, default=2026)
    p.add_argument('--config', default='configs/pointpillars_rzdg_sim.py',
                   help='detector config used with --checkpoint')
    p.add_argument('--checkpoint', help='trained detector: run it and geo-localize its output')
    return p.parse_args(argv)


def make_data(out: Path, args) -> Path:
    root = out / 'data'
    generate_dataset(root, preset='small', compact=False, scenes=args.scenes,
                     frames=args.frames, seed=args.seed, val_fraction=0.0, overwrite=True,
                     progress=True)
    return root


def table(rows) -> str:
    head = f'{"boxes":18s} {"fusion":7s} {"transform":9s} {"P":>6s} {"R":>6s} {"F1":>6s} ' \
           f'{"mean err m":>10s}'
    lines = [head, '-' * len(head)]
    for r in rows:
        err = '-' if r['mean_error_m'] is None else f'{r["mean_error_m"]:.3f}'
        lines.append(f'{r["boxes"]:18s} {r["fusion"]:7s} {r["transform"]:9s} '
                     f'{r["precision"]:6.3f} {r["recall"]:6.3f} {r["f1"]:6.3f} {err:>10s}')
    return '\n'.join(lines)


def geolocalize_all(root: Path, split: str = 'all', pred_dir=None) -> list[dict]:
    rows = []
    sources = [('detector output', None)] if pred_dir else BOXES
    for label, noise in sources:
        for fusion in FUSIONS:
            for transform in TRANSFORMS:
                res = run_geoloc(root, split=split, pred_dir=pred_dir, noise=noise,
                                 fusion=fusion, transform=transform, progress=False)
                rows.append(dict(boxes=label, fusion=fusion, transform=transform,
                                 **{k: res[k] for k in ('precision', 'recall', 'f1', 'tp', 'fp',
                                                        'fn', 'mean_error_m')}))
    return rows


def run_detector(root: Path, out: Path, args) -> Path:
    """tools/test.py with the checkpoint on the demo data; returns the prediction folder."""
    from tools.create_data import create_infos
    from tools.test import build_config, parse_args as test_args, run_test
    create_infos(root)
    pred_dir = out / 'predictions'
    cfg = build_config(test_args([args.config, args.checkpoint, '--data-root', str(root),
                                  '--work-dir', str(out / 'detector'),
                                  '--pred-dir', str(pred_dir)]))
    for name in ('test_dataloader',):
        cfg[name].dataset.ann_file = 'rzdg_infos_train.pkl'   # every demo scene is in train
    for metric in cfg.test_evaluator:
        metric['ann_file'] = str(root / 'rzdg_infos_train.pkl')
    run_test(cfg)
    return pred_dir


def main(argv=None):
    args = parse_args(argv)
    out = Path(args.out)
    root = make_data(out, args)
    rows = geolocalize_all(root)
    if args.checkpoint:
        rows += geolocalize_all(root, split='train', pred_dir=run_detector(root, out, args))
    print('\nGeo-localization on RZDG-Sim demo scenes, precision / recall / F1 at 1 m:')
    print(table(rows))
    best = run_geoloc(root, split='all', fusion=DEFAULT_FUSION, transform=DEFAULT_TRANSFORM,
                      out=out / 'results.json', geojson=out / 'objects.geojson',
                      plot=out / 'map.png', progress=False)
    atomic_dump_json(out / 'table.json', rows)
    print(f'\ndefault ({DEFAULT_FUSION} + {DEFAULT_TRANSFORM}, GT boxes): F1 {best["f1"]:.3f}; '
          f'wrote {out}/results.json, objects.geojson, map.png, table.json')
    return 0


if __name__ == '__main__':
    sys.exit(main())
