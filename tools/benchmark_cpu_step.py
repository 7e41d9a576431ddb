"""Measure what a training step of a config costs on this CPU: seconds per iteration and peak
resident memory at a few batch sizes, written to benchmarks/results/cpu_step.json.

    python tools/benchmark_cpu_step.py configs/pointpillars_rzdg_sim.py --data-root DIR \
        [--batches 1 2] [--iters 3] [--out benchmarks/results/cpu_step.json]

tools/train.py reads the file to warn, before a GPU-sized config starts on a machine without
CUDA, how much memory and time per iteration its batch would need here. Each batch size runs in
its own process (peak RSS is per process); the first iteration is warm-up and not timed.
"""
from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))
DEFAULT_OUT = REPO / 'benchmarks' / 'results' / 'cpu_step.json'


def parse_args(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    p.add_argument('config')
    p.add_argument('--data-root', required=True)
    p.add_argument('--batches', nargs='+', type=int, default=[1, 2])
    p.add_argument('--iters', type=int, default=3, help='iterations per batch size (+1 warm-up)')
    p.add_argument('--out', type=Path, default=DEFAULT_OUT)
    p.add_argument('--child-batch', type=int, help=argparse.SUPPRESS)
    return p.parse_args(argv)


def measure_one(args) -> dict:
    """In this process: build the runner, run warm-up + ``iters`` steps at one batch size."""
    from mmengine.runner import Runner
    from tools.train import build_config, parse_args as train_args
    cfg = build_config(train_args([args.config, '--data-root', args.data_root, '--work-dir',
                                   str(REPO / 'work_dirs' / 'cpu_step')]))
    cfg.train_dataloader.batch_size = args.child_batch
    cfg.train_dataloader.num_workers = 0
    cfg.train_dataloader.persistent_workers = False
    runner = Runner.from_cfg(cfg)
    loader = iter(runner.build_dataloader(cfg.train_dataloader))
    wrapper = runner.build_optim_wrapper(cfg.optim_wrapper)
    model = runner.model
    model.train()
    times = []
    for i in range(args.iters + 1):
        batch = next(loader)
        start = time.perf_counter()
        model.train_step(batch, optim_wrapper=wrapper)
        if i:
            times.append(time.perf_counter() - start)
    peak_gib = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 2 ** 20
    return {'batch': args.child_batch, 's_per_iter': sum(times) / len(times),
            'peak_rss_gib': peak_gib}


def main(argv=None):
    args = parse_args(argv)
    if args.child_batch is not None:
        print('RESULT ' + json.dumps(measure_one(args)))
        return
    rows = []
    for batch in args.batches:
        cmd = [sys.executable, __file__, args.config, '--data-root', args.data_root,
               '--iters', str(args.iters), '--child-batch', str(batch)]
        proc = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True)
        lines = [ln for ln in proc.stdout.splitlines() if ln.startswith('RESULT ')]
        if proc.returncode != 0 or not lines:
            tail = (proc.stdout + proc.stderr)[-2000:]
            raise SystemExit(f'batch {batch}: measurement failed (exit {proc.returncode}; a '
                             f'kill by signal 9 is the kernel OOM killer):\n{tail}')
        rows.append(json.loads(lines[-1][len('RESULT '):]))
        print(rows[-1], flush=True)
    results = json.loads(args.out.read_text()) if args.out.is_file() else {}
    from rzdg.utils.provenance import git_commit, machine_description
    results[Path(args.config).name] = {
        'rows': rows, 'command': ' '.join(['python', 'tools/benchmark_cpu_step.py', *sys.argv[1:]]),
        'machine': machine_description(),
        'commit': git_commit(REPO)}
    from rzdg.utils.io import atomic_dump_json
    atomic_dump_json(args.out, results, sort_keys=True)
    print(f'wrote {args.out}')


if __name__ == '__main__':
    main()
