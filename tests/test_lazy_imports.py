"""The pure-numpy packages load neither torch nor mmdet3d; the configs' ``custom_imports`` alone
registers RZDG and applies the compatibility layer. Each check runs in a fresh interpreter."""
import json
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
HEAVY = ('torch', 'mmdet3d', 'mmdet', 'mmcv', 'mmseg')


def _run(code: str):
    result = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                            cwd=REPO, timeout=600)
    assert result.returncode == 0, result.stderr
    return json.loads(result.stdout.strip().splitlines()[-1])


@pytest.mark.parametrize('module', ['rzdg', 'rzdg.apis', 'rzdg.geo', 'rzdg.publish',
                                    'rzdg.tracking', 'rzdg.sim', 'rzdg.format',
                                    'rzdg.format.predictions', 'rzdg.datasets.scenes',
                                    'rzdg.evaluation.detection_errors',
                                    'rzdg.evaluation.detection_frames'])
def test_pure_numpy_packages_import_no_torch(module):
    loaded = _run(f'import json, sys, {module}\n'
                  f'print(json.dumps([m for m in {HEAVY!r} if m in sys.modules]))')
    assert loaded == []


@pytest.mark.parametrize('module', ['rzdg.geo', 'rzdg.tracking', 'rzdg.publish'])
def test_the_geo_pipeline_imports_neither_the_simulator_nor_opencv(module):
    """Simulated noise is the caller's (a NoiseConfig passed in): ``rzdg.geo`` does not need
    ``rzdg.sim``, whose renderer loads cv2."""
    loaded = _run(f'import json, sys, {module}\n'
                  f"print(json.dumps(sorted(m for m in sys.modules if m == 'cv2' or "
                  f"m.startswith('rzdg.sim'))))")
    assert loaded == []


def test_config_custom_imports_register_and_patch():
    code = '''
import json
from mmengine.config import Config
cfg = Config.fromfile('configs/pointpillars_rzdg_sim_cpu.py')
from mmdet3d.registry import DATASETS, METRICS, MODELS
from mmengine.registry import HOOKS
from mmengine.registry import MODELS as ENGINE_MODELS
from mmengine.runner.checkpoint import CheckpointLoader
from rzdg.compat.checkpoint import load_checkpoint_file
print(json.dumps([cfg.custom_imports.imports, DATASETS.get('RZDGDataset') is not None,
                  METRICS.get('RZDGGeoMetric') is not None,
                  MODELS.get('FlatBNPillarFeatureNet') is not None,
                  HOOKS.get('InferenceTimeHook') is not None,
                  HOOKS.get('GeoOutputHook') is not None,
                  ENGINE_MODELS.get('RZDGTracker') is not None,
                  CheckpointLoader._schemes[''] is load_checkpoint_file]))
'''
    assert _run(code) == [['rzdg.openmmlab'], True, True, True, True, True, True, True]
