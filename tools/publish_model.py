"""Strip a training checkpoint to its weights for release (as mmdet3d's publish_model).

    python tools/publish_model.py CKPT OUT [--fp16] [--record RESULTS_JSON --model NAME]

``--fp16`` stores the weights in float16 (half the size; e.g. the ``make demo`` PointPillars,
2.4 MB); tools/test.py and ``load_from`` load either through the safe checkpoint loader.
``--record`` also writes ``OUT`` with suffix ``.json``: the training command, commit, seed, data
and metrics of ``--model`` from the learning benchmark's results JSON.
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path

from rzdg.utils.io import atomic_dump_json
from rzdg.utils.publish import publish_weights, release_record


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    p.add_argument('checkpoint')
    p.add_argument('out')
    p.add_argument('--fp16', action='store_true', help='store the weights in float16')
    p.add_argument('--record', type=Path, metavar='RESULTS_JSON',
                   help="the learning benchmark's results JSON to describe the release from")
    p.add_argument('--model', help='the model entry of --record (e.g. pointpillars)')
    args = p.parse_args(argv)
    if (args.record is None) != (args.model is None):
        p.error('--record and --model go together')
    record = None
    if args.record is not None:      # read and check before writing anything
        record = release_record(json.loads(args.record.read_text()), args.model,
                                Path(args.out).name)
    out = publish_weights(args.checkpoint, args.out, half=args.fp16)
    print(f'{out}: {out.stat().st_size / 1e6:.2f} MB')
    if record is not None:
        atomic_dump_json(out.with_suffix('.json'), record)
        print(f'{out.with_suffix(".json")}: release record')


if __name__ == '__main__':
    main()
