"""Release a checkpoint's weights alone: no optimizer state or message hub, optionally stored
in float16 (half the size; loading casts back to the model's float32 parameters)."""
from __future__ import annotations

from pathlib import Path


def publish_weights(ckpt, out, half: bool = False) -> Path:
    """Write ``{'state_dict', 'meta'}`` of ``ckpt`` to ``out`` atomically; the input is read
    through the project's safe checkpoint loader (rzdg.compat.checkpoint)."""
    import torch

    from rzdg.compat.checkpoint import load_checkpoint_file
    from rzdg.utils.io import atomic_path
    state = load_checkpoint_file(str(ckpt), map_location='cpu')
    if 'state_dict' not in state:
        raise ValueError(f'{ckpt}: no state_dict (not an mmengine checkpoint)')
    dtype = torch.float16 if half else torch.float32
    weights = {k: v.to(dtype) if v.is_floating_point() else v
               for k, v in state['state_dict'].items()}
    meta = {k: v for k, v in state.get('meta', {}).items()
            if k in ('epoch', 'iter', 'mmengine_version', 'experiment_name')}
    meta['weights_dtype'] = str(dtype).replace('torch.', '')
    with atomic_path(out) as tmp:
        torch.save({'state_dict': weights, 'meta': meta}, tmp)
    return Path(out)
