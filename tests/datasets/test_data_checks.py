"""Bad input stops before long work, naming the file: broken frames (tools/check_data.py and
tools/create_data.py), empty splits (tools/train.py, RZDGDataset), and info files that would
run code when unpickled (restricted unpickler, RZDG_TRUST_INFO_FILES)."""
import os
import pickle
import shutil

import numpy as np
import pytest

import rzdg.openmmlab  # noqa: F401  (compat layer: restricted info loading)
from rzdg.format import RZDGFormatError
from rzdg.utils.safe_pickle import TRUST_ENV, UnsafePickleError, load_pickle


@pytest.fixture
def root(sim_root, tmp_path):
    """A writable copy of the session fixture."""
    dst = tmp_path / 'data'
    shutil.copytree(sim_root, dst)
    return dst


def _first_train_frame(root):
    return (root / 'ImageSets' / 'train.txt').read_text().split()[0]


def _truncate_image(path):
    path.write_bytes(path.read_bytes()[:100])     # a valid PNG header, no pixels


def _empty_scan(path):
    path.write_bytes(b'')


def _truncated_scan(path):
    path.write_bytes(path.read_bytes()[:-6])


def _small_mask(path):
    import cv2
    cv2.imwrite(str(path), np.zeros((10, 12), np.uint8))


BREAKS = {
    'image_0': ('.png', _truncate_image, 'image does not decode'),
    'lidar': ('.bin', _empty_scan, 'empty point cloud'),
    'lidar_truncated': ('.bin', _truncated_scan, 'truncated point cloud'),
    'mask_0': ('.png', _small_mask, 'mask is 12x10 pixels, its image is'),
}


@pytest.mark.parametrize('kind', sorted(BREAKS))
def test_check_data_and_create_data_name_the_bad_file(kind, root, capsys):
    from rzdg.apis import create_infos
    from cli_lib import run_tool
    assert run_tool('check_data', ['--root', root]) == 0
    suffix, breaker, message = BREAKS[kind]
    frame = _first_train_frame(root)
    path = root / 'training' / kind.split('_truncated')[0] / f'{frame}{suffix}'
    assert path.is_file()
    breaker(path)
    capsys.readouterr()
    assert run_tool('check_data', ['--root', root]) == 1
    err = capsys.readouterr().err
    assert f'{path}: {message}' in err
    for f in root.glob('rzdg_infos_*.pkl'):
        f.unlink()
    with pytest.raises(RZDGFormatError, match=message) as exc:
        create_infos(root, workers=1)
    assert str(path) in str(exc.value)
    assert not (root / 'rzdg_infos_train.pkl').exists()


def _empty_split(root, name):
    (root / 'ImageSets' / f'{name}.txt').write_text('')
    return root / 'ImageSets' / f'{name}.txt'


@pytest.mark.parametrize('config,split', [('pointpillars_rzdg_sim', 'val'),
                                          ('segformer_rzdg_sim', 'seg_val')])
def test_train_stops_on_an_empty_split_before_mmengine(config, split, root, tmp_path, capsys):
    import torch
    from cli_lib import run_tool
    path = _empty_split(root, split)
    work_dir = tmp_path / 'work'
    code = run_tool('train', [f'configs/{config}.py', '--data-root', root, '--work-dir', work_dir])
    assert f'{path}: empty split: the val loop' in str(code)
    assert not work_dir.exists()          # mmengine's Runner was never built
    if not torch.cuda.is_available():     # the CPU guard spoke first (rzdg.utils.cpu_guard)
        err = capsys.readouterr().err
        assert 'is a GPU recipe: batch' in err and f'configs/{config}_cpu.py' in err


def test_rzdg_dataset_names_the_split_of_an_empty_info_file(root):
    from mmdet3d.datasets import KittiDataset  # noqa: F401  (registers the transforms)
    from rzdg.datasets.rzdg_dataset import RZDGDataset
    from rzdg.apis import create_infos
    _empty_split(root, 'val')
    create_infos(root, splits=('val',))
    with pytest.raises(RZDGFormatError, match='ImageSets/val.txt: empty split'):
        RZDGDataset(data_root=str(root), ann_file='rzdg_infos_val.pkl', pipeline=[],
                    modality=dict(use_lidar=True, use_camera=False))


# ------------------------------------------------------------------ info files
class _RunsCode:
    """Unpickling this calls os.getcwd: any callable would do, os.system too."""

    def __reduce__(self):
        return (os.getcwd, ())


def _evil_info(path):
    with open(path, 'wb') as f:
        pickle.dump({'metainfo': {'split': 'train'}, 'data_list': [_RunsCode()]}, f)
    return path


def test_info_files_of_create_data_and_mmengine_load_restricted(sim_root, tmp_path):
    import mmengine
    for name in ('rzdg_infos_train.pkl', 'rzdg_infos_val.pkl', 'rzdg_dbinfos_train.pkl'):
        with open(sim_root / name, 'rb') as f:
            plain = pickle.load(f)
        assert pickle.dumps(load_pickle(sim_root / name)) == pickle.dumps(plain)
        assert pickle.dumps(mmengine.load(sim_root / name)) == pickle.dumps(plain)
    # mmengine.dump writes protocol 2 (bytes via _codecs.encode): numpy data still loads
    data = {'a': np.arange(6, dtype=np.float32).reshape(2, 3), 's': np.float64(2.5),
            'i': np.int64(3), 'b': b'\x00\xff', 't': (1, 2.0, None, True), 'set': {1, 2}}
    mmengine.dump(data, tmp_path / 'p2.pkl')
    back = load_pickle(tmp_path / 'p2.pkl')
    assert np.array_equal(back['a'], data['a']) and back['a'].dtype == np.float32
    assert back['s'] == 2.5 and back['i'] == 3 and back['b'] == data['b']
    assert back['t'] == data['t'] and back['set'] == data['set']


@pytest.mark.parametrize('payload', [_RunsCode(), (eval, ('1',)), (getattr, (1, 'real'))])
def test_code_in_an_info_file_is_refused_unless_trusted(payload, tmp_path, monkeypatch):
    import mmengine
    path = tmp_path / 'evil.pkl'
    obj = payload
    if isinstance(payload, tuple):
        class _Reduce:
            def __reduce__(self):
                return payload
        obj = _Reduce()
    with open(path, 'wb') as f:
        pickle.dump({'data_list': [obj]}, f)
    monkeypatch.delenv(TRUST_ENV, raising=False)
    with pytest.raises(UnsafePickleError, match=f'{path}: refusing to unpickle .*{TRUST_ENV}=1'):
        load_pickle(path)
    with pytest.raises(UnsafePickleError, match='refusing to unpickle'):
        mmengine.load(str(path))
    monkeypatch.setenv(TRUST_ENV, '1')
    assert len(load_pickle(path)['data_list']) == 1
    assert len(mmengine.load(str(path))['data_list']) == 1


def test_datasets_and_gt_sampler_refuse_untrusted_info_files(sim_root, tmp_path, monkeypatch):
    from mmdet3d.datasets.transforms import ObjectSample  # noqa: F401
    from mmdet3d.registry import TRANSFORMS
    from mmengine.registry import DefaultScope

    from rzdg.datasets.rzdg_dataset import RZDGDataset
    monkeypatch.delenv(TRUST_ENV, raising=False)
    evil = _evil_info(tmp_path / 'rzdg_infos_train.pkl')
    with pytest.raises(UnsafePickleError, match=f'{evil}: refusing to unpickle posix.getcwd'):
        RZDGDataset(data_root=str(tmp_path), ann_file=str(evil), pipeline=[],
                    modality=dict(use_lidar=True, use_camera=False))
    sampler = dict(type='ObjectSample', db_sampler=dict(
        data_root=str(sim_root), info_path=str(evil), rate=1.0,
        prepare=dict(filter_by_difficulty=[-1]), classes=['road_beacon', 'barrier'],
        sample_groups=dict(road_beacon=1, barrier=1),
        points_loader=dict(type='LoadPointsFromFile', coord_type='LIDAR', load_dim=4,
                           use_dim=4)))
    good = dict(sampler, db_sampler=dict(sampler['db_sampler'],
                                         info_path=str(sim_root / 'rzdg_dbinfos_train.pkl')))
    # mmdet3d's scope explicitly: an earlier test's Runner may have left another one current
    with DefaultScope.overwrite_default_scope('mmdet3d'):
        with pytest.raises(UnsafePickleError, match='refusing to unpickle posix.getcwd'):
            TRANSFORMS.build(sampler)
        assert TRANSFORMS.build(good).db_sampler.db_infos
