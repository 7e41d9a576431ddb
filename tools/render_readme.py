"""Render the README's result blocks from the committed JSON artefacts.

    python tools/render_readme.py [--check] [--readme README.md] [--results benchmarks/results]

Every block between ``<!-- rzdg:begin NAME -->`` and ``<!-- rzdg:end NAME -->`` (lines of their
own) is replaced by what NAME's renderer gives from its JSON, and the README rewritten
atomically. ``--check`` writes nothing and exits 1 with a unified diff of each block that
differs from its JSON (tests/benchmark/test_readme_tables.py runs it); a broken marker exits 2.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from rzdg.benchmark.readme import BlockError, render
from rzdg.utils.io import atomic_write_text

REPO = Path(__file__).resolve().parents[1]


def parse_args(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    p.add_argument('--check', action='store_true',
                   help='change nothing; exit 1 with a diff of each block that differs')
    p.add_argument('--readme', type=Path, default=REPO / 'README.md')
    p.add_argument('--results', type=Path, default=REPO / 'benchmarks' / 'results',
                   help='folder of the JSON artefacts')
    return p.parse_args(argv)


def main(argv=None) -> int:
    args = parse_args(argv)
    text = args.readme.read_text()
    try:
        new, diffs = render(text, args.results, path=args.readme)
    except (BlockError, FileNotFoundError) as err:
        print(f'render_readme: {err}', file=sys.stderr)
        return 2
    if args.check:
        for diff in diffs:
            print(diff)
        if diffs:
            print(f'{len(diffs)} block(s) of {args.readme} differ from their JSON; run python '
                  'tools/render_readme.py', file=sys.stderr)
        return 1 if diffs else 0
    if new != text:
        atomic_write_text(args.readme, new)
    print(f'{args.readme}: {len(diffs)} block(s) rewritten')
    return 0


if __name__ == '__main__':
    sys.exit(main())
