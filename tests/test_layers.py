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


# What a module loads on import, by the libraries whose import alone takes 0.3 to 2 s here:
# scikit-learn (which loads scipy.stats), scipy.stats, torch, matplotlib, pybullet, OpenCV.
HEAVY_LIBRARIES = ("sklearn", "scipy.stats", "torch", "matplotlib", "pybullet", "cv2")


def heavy_libraries_loaded_by(*modules: str, libraries=HEAVY_LIBRARIES) -> list[str]:
    import subprocess
    import sys

    probe = f"import sys, {', '.join(modules)}; print(' '.join(n for n in {tuple(libraries)!r} if n in sys.modules))"
    result = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True)
    return result.stdout.split()


def test_the_snakefiles_imports_load_neither_scikit_learn_nor_scipy_stats():
    """Every `snakemake` command parses the Snakefile: its imports stay clear of the
    libraries no config check needs (they were 1.1 s of a 3.5 s dry run)."""
    snakefile_imports = set()
    for path in [REPO / "workflow/Snakefile", *sorted((REPO / "workflow/rules").glob("*.smk"))]:
        snakefile_imports |= set(re.findall(r"^from (vpce[\w.]*) import", path.read_text(), re.M))
    assert {"vpce.config", "vpce.config_checks"} <= snakefile_imports
    loaded = heavy_libraries_loaded_by(*sorted(snakefile_imports))
    assert not {"sklearn", "scipy.stats", "torch", "matplotlib"} & set(loaded), loaded


def test_the_steps_of_the_many_small_jobs_import_no_heavy_library():
    """A job imports its step's module before its own work: the modules behind most jobs of
    a run (`vpce/steps/__init__.py`) leave each heavy library to the functions that use it."""
    small_job_steps = ["analysis", "cells", "experiments", "export", "files", "report", "sensitivity"]
    assert heavy_libraries_loaded_by(*(f"vpce.steps.{name}" for name in small_job_steps)) == []


def test_the_modules_read_for_constants_leave_scipy_stats_to_the_functions_that_use_it():
    """The robustness and clusterings tables import the wall statistics for their level and
    Holm's adjustment, the claims for its functions; scipy.stats and scipy.optimize (0.8 s
    here) wait for the functions that need them (the claims' `implied_df` among them)."""
    modules = ["vpce.analysis.wall_statistics", "vpce.analysis.claims", "vpce.analysis.robustness"]
    assert heavy_libraries_loaded_by(*modules, "vpce.analysis.clusterings") == []


def test_encoding_with_fitted_cells_loads_no_clustering():
    """The estimator needs scikit-learn's base classes; its clusterings and the Table 1
    metrics are imported by `fit` and `clustering_quality`, which the jobs that only encode
    (analyse_model, encode_probes, place_field_gallery) never call."""
    clusterings = ("sklearn.cluster", "sklearn.mixture", "sklearn.metrics")
    assert heavy_libraries_loaded_by("vpce.encoding.place_cells", libraries=clusterings) == []


def test_the_import_check_sees_a_heavy_library():
    assert "sklearn" in heavy_libraries_loaded_by("vpce.encoding.place_cells")
