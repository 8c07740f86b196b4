"""The package's layers: every import points down (or stays within its layer), no module
reaches the workflow layer, and the README's layout names every module."""

from __future__ import annotations

import ast
import re

from conftest import REPO

SOURCE = REPO / "src"
# Lowest first. A module may import its own layer and the layers below it.
LAYERS = [
    ("vpce", "vpce.seeds", "vpce.validation", "vpce.io", "vpce.nwb"),
    ("vpce.world",),
    ("vpce.encoding",),
    ("vpce.analysis",),
    ("vpce.figures",),
    ("vpce.config", "vpce.config_checks"),
    ("vpce.steps",),
    ("vpce.cli",),
]


def module_name(path) -> str:
    parts = list(path.relative_to(SOURCE).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def layer_of(name: str) -> int:
    best, rank = -1, None
    for index, prefixes in enumerate(LAYERS):
        for prefix in prefixes:
            if (name == prefix or name.startswith(prefix + ".")) and len(prefix) > best:
                best, rank = len(prefix), index
    assert rank is not None, name
    return rank


def imports_of(path) -> set[str]:
    """Absolute names of the vpce modules one file imports (top level and inside functions)."""
    name = module_name(path)
    package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            found |= {alias.name for alias in node.names}
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                found.add(".".join(base + ([node.module] if node.module else [])))
            else:
                found.add(node.module)
    return found


def test_imports_point_down():
    upward = []
    for path in sorted((SOURCE / "vpce").rglob("*.py")):
        name = module_name(path)
        for imported in imports_of(path):
            if imported.split(".")[0] == "snakemake":
                upward.append(f"{name} imports the workflow layer ({imported})")
            elif imported.split(".")[0] == "vpce" and imported != "vpce" and layer_of(imported) > layer_of(name):
                upward.append(f"{name} -> {imported}")
    assert not upward, upward


def test_layer_check_catches_an_upward_import():
    assert layer_of("vpce.world.arena") < layer_of("vpce.steps.simulation")
    assert layer_of("vpce.io") < layer_of("vpce.encoding.place_cells") < layer_of("vpce.analysis.decoding")


def test_the_readme_layout_names_every_module():
    readme = (REPO / "README.md").read_text()
    layout = readme[readme.index("## Layout") : readme.index("## What the workflow does")]
    for path in sorted((SOURCE / "vpce").rglob("*.py")):
        name = module_name(path)
        if name == "vpce":
            continue
        leaf = name.rsplit(".", 1)[1]
        parent = "/".join(name.split(".")[:-1])
        assert re.search(rf"`{re.escape(leaf)}`|`{re.escape(leaf)}/`", layout), f"README layout omits {name}"
        assert f"src/{parent}/" in layout, f"README layout has no row for src/{parent}/"


def test_rule_scripts_only_unpack_and_call_a_step():
    """A rule script imports nothing but `log_to_file` and the steps; it reads and writes no file."""
    for path in sorted((REPO / "workflow/scripts").glob("*.py")):
        tree = ast.parse(path.read_text())
        imported = {
            (node.module, alias.name)
            for node in ast.walk(tree)
            if isinstance(node, ast.ImportFrom)
            for alias in node.names
        }
        plain = [node for node in ast.walk(tree) if isinstance(node, ast.Import)]
        assert not plain, f"{path.name} imports a module outside the steps"
        for module, name in imported:
            assert module.startswith("vpce.steps.") or (module, name) == ("vpce.io", "log_to_file"), (path.name, module)
        calls = {
            node.func.id for node in ast.walk(tree) if isinstance(node, ast.Call) and isinstance(node.func, ast.Name)
        }
        assert not calls & {"open", "print"}, path.name
