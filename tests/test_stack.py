"""The pinned OpenMMLab stack is installed, and ``import rzdg.openmmlab`` registers into the right
scopes."""
import rzdg


def test_stack_versions_are_the_pins():
    found = rzdg.check_stack(verbose=False)
    assert found == rzdg.PINNED_VERSIONS


def test_openmmlab_registration():
    from mmdet3d.registry import DATASETS as DET3D_DATASETS
    from mmseg.registry import DATASETS as SEG_DATASETS

    import rzdg.openmmlab  # noqa: F401
    assert DET3D_DATASETS.get('RZDGDataset') is not None
    assert SEG_DATASETS.get('RZDGSegDataset') is not None
    # the 3D dataset is not in mmseg's scope, nor the seg dataset in mmdet3d's
    assert 'RZDGDataset' not in SEG_DATASETS.module_dict
    assert 'RZDGSegDataset' not in DET3D_DATASETS.module_dict


def test_compat_layer_applied():
    import rzdg.openmmlab  # noqa: F401
    from mmcv.ops import scatter_points
    from mmengine.runner.checkpoint import CheckpointLoader

    from rzdg.compat.checkpoint import load_checkpoint_file
    assert getattr(scatter_points.dynamic_scatter, '_rzdg_cpu_path', False)
    assert CheckpointLoader._schemes[''] is load_checkpoint_file


def test_requirements_txt_is_satisfied_by_the_installed_stack():
    """The hand-install file resolves, offline, to exactly what `make setup` installed."""
    import subprocess
    import sys
    from pathlib import Path
    root = Path(__file__).resolve().parents[1]
    result = subprocess.run(
        [sys.executable, '-m', 'pip', 'install', '--disable-pip-version-check', '--dry-run',
         '--no-index', '-r', str(root / 'requirements.txt')],
        capture_output=True, text=True, cwd=root)
    assert result.returncode == 0, result.stderr
    assert 'Would install' not in result.stdout, result.stdout
