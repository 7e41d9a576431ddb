"""The main job on built-in data (``make demo``): synthetic roadwork zones -> detection ->
geo-localization.

    python tools/demo.py [--out work_dirs/demo] [--scenes 3] [--frames 80] [--seed 2027]
        [--config CONFIG --checkpoint CKPT | --no-detector]

1. RZDG-Sim writes a small dataset (a 64-beam LiDAR as the CPU detector was trained on, a
   small camera, full-size roadwork zones) to ``OUT/data``, with the paper's GNSS/INS noise
   (20 mm, 2 deg heading).  Layouts are keyed by seed and scene index, so the demo's seed
   (:data:`DEMO_SEED`) is none a shipped model trained on (their records in checkpoints/*.json
   name it) nor a tuning seed: the detector rows are measured on layouts it never saw, and
   the demo refuses a checkpoint's own training seed.
2. The detector (default: the committed CPU PointPillars, checkpoints/, trained by
   tools/benchmark_learning.py) runs on it through tools/test.py.
3. The tracker-based geo-localization runs with the ground-truth boxes, with simulated
   detector noise (``rzdg/sim/noise.py``) and with the detector's predictions, for the fusions
   LF / WA (the paper) / robust (ours) x the paper's and the exact transform: one table.
4. The default combination writes ``OUT/results.json``, ``OUT/objects.geojson`` (objects and
   roadwork-zone polygons), ``OUT/map.png`` and, for map users, the WZDx 4.2 feeds
   ``OUT/wzdx_work_zones.geojson`` (one road event per zone) and ``OUT/wzdx_devices.geojson``
   (one location marker per object), with the default WZDxOptions (rzdg/publish/wzdx.py).
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import json  # noqa: E402

from rzdg.geo.config import load_geoloc_config  # noqa: E402
from rzdg.geo.pipeline import run_geoloc  # noqa: E402
from rzdg.sim import generate_dataset  # noqa: E402
from rzdg.utils.io import atomic_dump_json  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
DEMO_CONFIG = str(REPO / 'configs' / 'pointpillars_rzdg_sim_cpu.py')
DEMO_CHECKPOINT = str(REPO / 'checkpoints' / 'pointpillars_rzdg_sim_cpu.pth')
# not the shipped detector's training seed (2026, its record's ``seed``), not a tuning seed
# (rzdg.benchmark.learning.TUNING_SEEDS): drives no shipped model or setting has seen
DEMO_SEED = 2027
DEMO_LIDAR = dict(lidar_beams=64, lidar_columns=1024)   # the detector's training LiDAR
DEFAULT = load_geoloc_config()     # configs/geoloc/default.py
FUSIONS = ('lf', 'wa', DEFAULT['fusion']['method'])
TRANSFORMS = ('paper', 'exact')
BOXES = (('GT boxes', None), ('noisy detections', 'detector'))
WZDX_WORK_ZONES, WZDX_DEVICES = 'wzdx_work_zones.geojson', 'wzdx_devices.geojson'


def parse_args(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    p.add_argument('--out', default='work_dirs/demo')
    p.add_argument('--scenes', type=int, default=3)
    p.add_argument('--frames', type=int, default=80, help='frames per scene (10 Hz)')
    p.add_argument('--seed', type=int, default=DEMO_SEED,
                   help="drive layouts' seed; not the detector's training seed")
    p.add_argument('--config', default=DEMO_CONFIG, help='detector config of --checkpoint')
    p.add_argument('--checkpoint', default=DEMO_CHECKPOINT,
                   help='trained detector: run it and geo-localize its output')
    p.add_argument('--no-detector', action='store_true', help='GT boxes and noise only')
    p.add_argument('--record', type=Path, metavar='JSON',
                   help='also write the table with seed, checkpoint, commit and machine here '
                        '(the README demo table: benchmarks/results/demo.json)')
    args = p.parse_args(argv)
    if args.no_detector:
        args.checkpoint = None
    elif not Path(args.checkpoint).is_file():
        p.error(f'--checkpoint {args.checkpoint}: file not found (or pass --no-detector)')
    else:
        seed = training_seed(args.checkpoint)
        if seed is None:
            print(f'warning: {args.checkpoint} has no release record with its training seed '
                  f'(CKPT.json, tools/publish_model.py --record): the demo cannot tell whether '
                  f'--seed {args.seed} drives were in its training data', file=sys.stderr)
        elif seed == args.seed:
            p.error(f'--seed {args.seed} is the training seed of {args.checkpoint} (its record '
                    f'{Path(args.checkpoint).with_suffix(".json")}): the detector would be '
                    f'measured on the layouts it was trained on; use another seed (default '
                    f'{DEMO_SEED}) or --no-detector')
    return args


def training_seed(checkpoint) -> int | None:
    """The seed of the data a released checkpoint was trained on: ``seed`` of its release
    record ``CKPT.json`` (tools/publish_model.py --record), None without a record."""
    record = Path(checkpoint).with_suffix('.json')
    if not record.is_file():
        return None
    seed = json.loads(record.read_text()).get('seed')
    if seed is None:
        raise ValueError(f'{record}: release record without the training seed ("seed")')
    return int(seed)


def make_data(out: Path, args) -> Path:
    root = out / 'data'
    generate_dataset(root, preset='small', compact=False, scenes=args.scenes,
                     frames=args.frames, seed=args.seed, val_fraction=0.0, overwrite=True,
                     progress=True, **(DEMO_LIDAR if args.checkpoint else {}))
    return root


def table(rows) -> str:
    head = f'{"boxes":24s} {"fusion":7s} {"transform":9s} {"P":>6s} {"R":>6s} {"F1":>6s} ' \
           f'{"mean err m":>10s}'
    lines = [head, '-' * len(head)]
    for r in rows:
        err = '-' if r['mean_error_m'] is None else f'{r["mean_error_m"]:.3f}'
        lines.append(f'{r["boxes"]:24s} {r["fusion"]:7s} {r["transform"]:9s} '
                     f'{r["precision"]:6.3f} {r["recall"]:6.3f} {r["f1"]:6.3f} {err:>10s}')
    return '\n'.join(lines)


def geolocalize_all(root: Path, split: str = 'all', pred_dir=None,
                    label: str = 'detector') -> list[dict]:
    rows = []
    sources = [(label, None)] if pred_dir else BOXES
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
        metric['ann_file'] = 'rzdg_infos_train.pkl'   # under the metric's data_root
    run_test(cfg)
    return pred_dir


def main(argv=None):
    args = parse_args(argv)
    out = Path(args.out)
    root = make_data(out, args)
    rows = geolocalize_all(root)
    if args.checkpoint:
        name = Path(args.config).stem.split('_rzdg')[0]
        rows += geolocalize_all(root, split='train', pred_dir=run_detector(root, out, args),
                                label=f'{name} (trained)')
    print('\nGeo-localization on RZDG-Sim demo scenes, precision / recall / F1 at 1 m:')
    print(table(rows))
    best = run_geoloc(root, split='all', config=DEFAULT,
                      out=out / 'results.json', geojson=out / 'objects.geojson',
                      plot=out / 'map.png', wzdx=out / WZDX_WORK_ZONES,
                      wzdx_devices=out / WZDX_DEVICES, progress=False)
    atomic_dump_json(out / 'table.json', rows)
    if args.record is not None:
        from rzdg.utils.provenance import git_commit, machine_description
        atomic_dump_json(args.record, dict(
            rows=rows, seed=args.seed, scenes=args.scenes, frames=args.frames,
            checkpoint=args.checkpoint or None, commit=git_commit(REPO),
            machine=machine_description(), command=' '.join(['python', 'tools/demo.py',
                                                             *sys.argv[1:]])))
    print(f'\ndefault ({DEFAULT["fusion"]["method"]} + {DEFAULT["transform"]["method"]}, GT '
          f'boxes): F1 {best["f1"]:.3f}; '
          f'wrote {out}/results.json, objects.geojson, map.png, table.json, {WZDX_WORK_ZONES}, '
          f'{WZDX_DEVICES}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
