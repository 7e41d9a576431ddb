"""Check a config's GT sampler before training: a class that ``sample_groups`` asks for but
whose GT-database entries the ``prepare`` filters all drop makes mmdet3d's ``ObjectSample``
fail deep inside the first batch (``ValueError: need at least one array to stack``).

``tools/train.py`` runs :func:`check_config_gt_samplers` before mmengine builds the Runner.
"""
from __future__ import annotations

from pathlib import Path


class GTSamplerError(ValueError):
    """A GT sampler of the training pipeline cannot sample a class it is configured for."""


def object_sample_steps(node, path=''):
    """``(key path, ObjectSample step)`` of every GT-sampling step under ``node``; the path is
    the ``--cfg-options`` key of the step (list items by index)."""
    if isinstance(node, dict):
        if node.get('type') == 'ObjectSample' and isinstance(node.get('db_sampler'), dict):
            yield path, node
        items = node.items()
    elif isinstance(node, (list, tuple)):
        items = enumerate(node)
    else:
        return
    for key, value in items:
        yield from object_sample_steps(value, f'{path}.{key}' if path else str(key))


def counts_through_filters(db_infos: dict, prepare: dict, classes) -> list[tuple]:
    """Entries per class as loaded and after each ``prepare`` filter, in the sampler's order,
    filtered by mmdet3d's own ``DataBaseSampler`` functions: ``[(filter, value, {class: n})]``
    (the first row is ``(None, None, loaded counts)``)."""
    from mmdet3d.datasets.transforms.dbsampler import DataBaseSampler
    infos = {name: list(db_infos.get(name, [])) for name in {*db_infos, *classes}}
    steps = [(None, None, {name: len(infos[name]) for name in classes})]
    for prep_func, value in prepare.items():
        infos = getattr(DataBaseSampler, prep_func)(infos, value)
        steps.append((prep_func, value, {name: len(infos[name]) for name in classes}))
    return steps


def _looser_option(key_path: str, prep_func: str, name: str) -> str:
    """The ``--cfg-options`` setting that turns off the filter ``prep_func`` for ``name``."""
    if prep_func == 'filter_by_min_points':
        return f'{key_path}.prepare.{prep_func}.{name}=0'
    return f'{key_path}.prepare.{prep_func}=[]'


def check_gt_sampler(db_sampler: dict, key_path: str = 'db_sampler'):
    """Raise :class:`GTSamplerError` if the database index is missing or a class sampled with
    a positive count keeps no entry after the sampler's filters."""
    from rzdg.utils.safe_pickle import load_info
    info_path = db_sampler['info_path']
    if not Path(info_path).is_file():
        raise GTSamplerError(f'{info_path}: missing GT-database index (ObjectSample of the '
                             'train pipeline reads it; tools/create_data.py writes it)')
    groups = {name: int(n) for name, n in db_sampler.get('sample_groups', {}).items()}
    if float(db_sampler.get('rate', 1.0)) <= 0:
        return
    steps = counts_through_filters(load_info(info_path, db_sampler.get('backend_args')),
                                   db_sampler.get('prepare', {}), list(groups))
    empty = [name for name, count in groups.items() if count > 0 and not steps[-1][2][name]]
    if not empty:
        return
    described, looser, zero_groups = [], [], []
    for name in empty:
        history = [f'{steps[0][2][name]} loaded']
        for prep_func, value, counts in steps[1:]:
            shown = value.get(name) if isinstance(value, dict) else value
            history.append(f'{counts[name]} after {prep_func} {shown}')
        described.append(f'{groups[name]} {name!r} per frame ({", ".join(history)})')
        emptying = next((f for f, _, counts in steps[1:] if not counts[name]), None)
        if emptying:
            looser.append(_looser_option(key_path, emptying, name))
        zero_groups.append(f'{key_path}.sample_groups.{name}=0')
    difficulty_note = (' (filter_by_difficulty drops the listed KITTI difficulties; -1 marks '
                       'objects too small, occluded or truncated for easy / moderate / hard)'
                       if any('filter_by_difficulty' in option for option in looser) else '')
    raise GTSamplerError(
        f'the GT sampler (ObjectSample) of the train pipeline samples up to '
        f'{" and ".join(described)}, but no such entry of {info_path} passes its filters, so '
        'mmdet3d would fail in the first batch with "need at least one array to stack". Fix '
        f'with one of: more data with {" / ".join(map(repr, empty))} objects (more scenes or '
        f'frames){difficulty_note}; '
        + (f'looser filters (--cfg-options {" ".join(looser)}); ' if looser else '')
        + f'no sampling of the class (--cfg-options {" ".join(zero_groups)}).')


def check_config_gt_samplers(cfg):
    """:func:`check_gt_sampler` on every ObjectSample step of the config's train dataloader."""
    loader = cfg.get('train_dataloader') or {}
    for path, step in object_sample_steps(loader.get('dataset', {}), 'train_dataloader.dataset'):
        check_gt_sampler(step['db_sampler'], f'{path}.db_sampler')
