"""Wall times of ``make setup`` / ``make test`` into a committed JSON (``make ... RECORD=1``,
benchmarks/results/suite_times.json), one entry per command with commit, machine and date, for
the README's "make test" block (tools/render_readme.py).

    python -m rzdg.utils.suite_record --out JSON --key make_setup --since EPOCH_S
"""
from __future__ import annotations

import argparse
import json
import time
from datetime import datetime, timezone
from pathlib import Path

from rzdg.utils.io import atomic_dump_json
from rzdg.utils.provenance import git_commit, machine_description

KEYS = ('make_setup', 'make_test')


def record_duration(path, key: str, seconds: float, repo='.', **extra) -> dict:
    """Merge ``{key: entry}`` into the JSON at ``path`` (created if missing) and return the
    entry: ``seconds`` rounded to 0.1 s, the repository's commit, the machine, the UTC date and
    ``extra`` (test counts, workers)."""
    if key not in KEYS:
        raise ValueError(f'key must be one of {KEYS}, got {key!r}')
    if not seconds >= 0:
        raise ValueError(f'seconds must be >= 0, got {seconds!r}')
    path = Path(path)
    try:
        record = json.loads(path.read_text()) if path.is_file() else {}
    except json.JSONDecodeError as err:
        raise ValueError(f'{path}: not JSON ({err}); fix or delete it') from None
    entry = dict(seconds=round(float(seconds), 1), commit=git_commit(Path(repo)),
                 machine=machine_description(),
                 date=datetime.now(timezone.utc).strftime('%Y-%m-%dT%H:%M:%SZ'), **extra)
    record[key] = entry
    atomic_dump_json(path, record)
    return entry


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    p.add_argument('--out', required=True)
    p.add_argument('--key', required=True, choices=KEYS)
    p.add_argument('--since', type=float, required=True, help='start time, seconds since epoch')
    args = p.parse_args(argv)
    entry = record_duration(args.out, args.key, time.time() - args.since)
    print(f"{args.out}: {args.key} {entry['seconds']:.0f} s")
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
