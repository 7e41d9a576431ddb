"""Strip a training checkpoint to its weights for release (as mmdet3d's publish_model).

    python tools/publish_model.py CKPT OUT [--fp16]

``--fp16`` stores the weights in float16 (half the size; e.g. the ``make demo`` PointPillars,
2.4 MB); tools/test.py and ``load_from`` load either through the safe checkpoint loader.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from rzdg.utils.publish import publish_weights  # noqa: E402


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    p.add_argument('checkpoint')
    p.add_argument('out')
    p.add_argument('--fp16', action='store_true', help='store the weights in float16')
    args = p.parse_args(argv)
    out = publish_weights(args.checkpoint, args.out, half=args.fp16)
    print(f'{out}: {out.stat().st_size / 1e6:.2f} MB')


if __name__ == '__main__':
    main()
