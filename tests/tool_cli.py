"""Run a ``tools/*.py`` command line in this process, as ``python tools/<name>.py ARGS`` runs
it (``__main__``), so tests exercise the tools without importing them as a package."""
from __future__ import annotations

import runpy
import sys
from pathlib import Path

TOOLS = Path(__file__).resolve().parents[1] / 'tools'


def run_tool(name: str, argv=()):
    """The tool's exit status: 0 when it ends normally (or exits with None), else its
    ``SystemExit`` code (an int, or the message of ``raise SystemExit('error: ...')``)."""
    path = TOOLS / f'{name}.py'
    saved = sys.argv
    sys.argv = [str(path), *map(str, argv)]
    try:
        runpy.run_path(str(path), run_name='__main__')
    except SystemExit as exc:
        return 0 if exc.code is None else exc.code
    finally:
        sys.argv = saved
    return 0
