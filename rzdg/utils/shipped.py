"""Where the files RZDG reads at run time live: in a source checkout (an editable install,
``make setup``) its own, else the copies a wheel ships under ``rzdg/.mim/`` (``setup.py``), so
that ``pip install .`` finds its default configs."""
from __future__ import annotations

from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1]
CHECKOUT = PACKAGE.parent
MIM = PACKAGE / '.mim'


def shipped_path(relative: str) -> Path:
    """``relative`` (e.g. ``configs/geoloc/default.py``) in the checkout the package runs from,
    or in the installed package's ``.mim`` copy."""
    base = CHECKOUT if (CHECKOUT / 'setup.py').is_file() else MIM
    return base / relative
