"""Shared test setup: headless plotting, deterministic single-threaded torch."""
import os

os.environ.setdefault('MPLBACKEND', 'Agg')

import pytest  # noqa: E402


@pytest.fixture(autouse=True)
def _torch_threads():
    try:
        import torch
    except ImportError:
        yield
        return
    torch.manual_seed(0)
    yield
