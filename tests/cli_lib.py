"""The ``main`` of a script under tools/, loaded from its file (the tools are scripts, not a
package the tests should import through)."""
import importlib.util
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def tool_main(name: str):
    """``tools/<name>.py``'s ``main`` function."""
    spec = importlib.util.spec_from_file_location(f'{name}_cli', REPO / 'tools' / f'{name}.py')
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.main
