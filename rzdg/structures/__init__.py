"""Geometric conventions shared by every reader, transform and model of RZDG."""
from . import frames  # noqa: F401
