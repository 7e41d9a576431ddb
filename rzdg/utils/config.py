"""Config helpers shared by the tools."""
from __future__ import annotations


def walk_config(node):
    """Every dict inside a (nested) config, depth first."""
    if isinstance(node, dict):
        yield node
        for value in node.values():
            yield from walk_config(value)
    elif isinstance(node, (list, tuple)):
        for value in node:
            yield from walk_config(value)


def set_data_root(cfg, root: str):
    """Point every dataset, GT sampler and metric of ``cfg`` from its ``data_root`` to ``root``
    (paths under the old root keep their relative part). Returns ``cfg``."""
    root = str(root).rstrip('/') + '/'
    old_root = cfg.get('data_root')
    if not old_root:
        raise ValueError('the config defines no data_root to replace')
    tree = cfg._cfg_dict if hasattr(cfg, '_cfg_dict') else cfg
    for node in walk_config(tree):
        for key in ('data_root', 'info_path', 'ann_file'):
            value = node.get(key)
            if isinstance(value, str) and value.startswith(old_root):
                node[key] = root + value[len(old_root):]
    cfg['data_root'] = root
    return cfg


def innermost_dataset(dataset_cfg):
    """The dataset config inside RepeatDataset / CBGS-style wrappers."""
    while 'dataset' in dataset_cfg:
        dataset_cfg = dataset_cfg['dataset']
    return dataset_cfg
