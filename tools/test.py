"""Evaluate a checkpoint with mmengine's Runner: metric tables, inference time, predictions.

    python tools/test.py CONFIG CHECKPOINT [--work-dir DIR] [--show-dir DIR]
        [--pred-dir DIR] [--cfg-options k=v ...] [--launcher ...]

Prints the metric tables (AP3D / APBEV and geo P/R/F1 for detectors, IoU / Acc for segmenters)
and the inference time per frame; writes ``<work_dir>/metrics.json`` and, for detectors, the
per-frame KITTI result files under ``--pred-dir`` (default ``<work_dir>/predictions``), which
``tools/geoloc.py --pred`` reads.
"""
from __future__ import annotations

import argparse
import os.path as osp
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from mmengine.config import Config  # noqa: E402
from mmengine.runner import Runner  # noqa: E402

from rzdg.utils.io import atomic_dump_json  # noqa: E402
from tools.train import add_common_args, check_splits, finish_args, load_config  # noqa: E402


def parse_args(argv=None):
    parser = argparse.ArgumentParser(description='Test (and evaluate) an RZDG model')
    parser.add_argument('config', help='test config file path')
    parser.add_argument('checkpoint', help='checkpoint file')
    parser.add_argument('--work-dir', help='the dir to save logs and metrics')
    parser.add_argument('--show-dir', help='save visualised predictions to this dir')
    parser.add_argument('--pred-dir', help='per-frame KITTI result files of a 3D detector '
                                           '(default: <work_dir>/predictions)')
    add_common_args(parser)
    return finish_args(parser.parse_args(argv))


def build_config(args) -> Config:
    cfg = load_config(args)
    cfg.load_from = args.checkpoint
    pred_dir = args.pred_dir or osp.join(cfg.work_dir, 'predictions')
    evaluators = cfg.test_evaluator if isinstance(cfg.test_evaluator, list) else [
        cfg.test_evaluator]
    for metric in evaluators:
        if metric.get('type') == 'RZDGKittiMetric' and not metric.get('pred_dir'):
            metric['pred_dir'] = pred_dir
    if args.show_dir:
        vis = cfg.default_hooks.get('visualization')
        if vis is None:
            raise SystemExit('--show-dir: the config has no visualization hook')
        vis.draw, vis.test_out_dir = True, args.show_dir
    return cfg


def metrics_with_hook_scalars(runner: Runner) -> dict:
    """``runner.test()``'s metrics plus the hooks' figures from the message hub (the config's
    InferenceTimeHook publishes ``inference_ms_per_frame`` there)."""
    from rzdg.engine.inference_time_hook import SCALAR
    metrics = runner.test()
    if SCALAR in runner.message_hub.log_scalars:
        metrics[SCALAR.split('/', 1)[1]] = runner.message_hub.get_scalar(SCALAR).current()
    return metrics


def run_test(cfg: Config) -> dict:
    """Test with a built config; writes ``<work_dir>/metrics.json``."""
    runner = Runner.from_cfg(cfg)
    metrics = metrics_with_hook_scalars(runner)
    if runner.rank == 0:
        path = osp.join(cfg.work_dir, 'metrics.json')
        atomic_dump_json(path, {k: float(v) if hasattr(v, '__float__') else v
                                for k, v in metrics.items()})
        runner.logger.info(f'metrics written to {path}')
    return metrics


def main(argv=None):
    cfg = build_config(parse_args(argv))
    check_splits(cfg, ('test',))
    return run_test(cfg)


if __name__ == '__main__':
    main()
