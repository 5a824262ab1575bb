"""The one-patch layer never imports the surface-network layer (the folders are the layers)."""

import ast
from pathlib import Path

import quadcore

PATCH_LAYER = Path(quadcore.__file__).parent / "patch"


def test_the_one_patch_layer_imports_nothing_of_the_network_layer():
    for path in sorted(PATCH_LAYER.glob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom):
                module = ("." * node.level) + (node.module or "")
                assert not (node.level >= 2 and module.lstrip(".").startswith("network")), (path.name, module)
                assert not module.startswith("quadcore.network"), (path.name, module)
            elif isinstance(node, ast.Import):
                assert not any(alias.name.startswith("quadcore.network") for alias in node.names), path.name


def test_old_module_paths_are_the_moved_modules():
    import quadcore.session
    import quadcore.shapes
    import quadcore.surface

    assert quadcore.surface is quadcore.network.surface and quadcore.session is quadcore.network.session
    assert quadcore.shapes is quadcore.patch.shapes
    from quadcore.network import MAX_SMOOTHING_ROUNDS, NetworkError  # the layer is the facade's namespace too

    assert NetworkError is quadcore.NetworkError and MAX_SMOOTHING_ROUNDS == 100
