"""RZDG_PLAIN_CONFIG_DUMPS: load_config's configs dump without yapf, and both dumps load back
to the same config."""
import pytest
from mmengine.config import Config

import rzdg.openmmlab  # noqa: F401
from rzdg.apis.config import PLAIN_DUMPS_ENV, load_config

CONFIG = 'configs/mvxnet_rzdg_sim_cpu.py'


@pytest.mark.parametrize('plain', [False, True])
def test_a_dump_loads_back_to_the_same_config(plain, monkeypatch, tmp_path):
    monkeypatch.setenv(PLAIN_DUMPS_ENV, '1' if plain else '0')
    cfg = load_config(CONFIG, work_dir=tmp_path)
    calls = []
    import mmengine.config.config as mm_config
    real = mm_config.FormatCode
    monkeypatch.setattr(mm_config, 'FormatCode', lambda *a, **k: calls.append(1) or real(*a, **k))
    path = tmp_path / 'dump.py'
    cfg.dump(str(path))
    assert bool(calls) is not plain           # yapf ran only for the formatted dump
    assert Config.fromfile(str(path)).to_dict() == cfg.to_dict()
