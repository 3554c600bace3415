"""Grounded layers: no module of pcenv imports from a layer above its own (lazy imports inside
functions included), so the package reads bottom-up and has no hidden import cycles.

A unit is a top-level module or subpackage of ``pcenv``. The layers, bottom to top, are below; a
unit may import its own modules and those of lower layers only. ``pcenv/__init__.py`` (the lazy
public API) and the command line sit on top. Two rules inside the solver: the modal solver does not
import the reference solver, and the one builder of systems and steppers is the only solver module
that imports both solvers.

Imports by string (the lazy names of ``pcenv/__init__.py``, the environments' entry points) are not
seen; they sit at the top layer or name modules of the environments' layer.
"""

from __future__ import annotations

import ast
from pathlib import Path

PKG = Path(__file__).resolve().parents[1] / "pcenv"

LAYERS = [
    {"errors"},
    {"io", "notice", "numerics"},
    {"config", "metrics"},
    {"irregularity", "catenary", "pantograph", "plotting"},
    {"solver"},
    {"simulation"},
    {"validation", "reproduce", "envs"},
    {"benchmark", "controllers", "sweep"},
    {"evaluation", "rllib"},
    {"cli"},
    {"__main__", "__init__"},
]
LAYER_OF = {unit: i for i, layer in enumerate(LAYERS) for unit in layer}


def _unit(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "__init__"


def _imports(path: Path) -> list[tuple[str, int]]:
    """(imported pcenv module, line) for every import in the file, also those inside functions."""
    out = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            if node.module == "pcenv":
                out += [(f"pcenv.{a.name}", node.lineno) for a in node.names]
            elif node.module.startswith("pcenv."):
                out.append((node.module, node.lineno))
        elif isinstance(node, ast.Import):
            out += [(a.name, node.lineno) for a in node.names if a.name.startswith("pcenv.")]
    return out


def _modules():
    for path in sorted(PKG.rglob("*.py")):
        rel = path.relative_to(PKG.parent).with_suffix("")
        name = ".".join(rel.parts)
        yield (name[: -len(".__init__")] if name.endswith(".__init__") else name), path


def test_every_unit_has_a_layer():
    units = {_unit(name) for name, _ in _modules()}
    assert units <= set(LAYER_OF), sorted(units - set(LAYER_OF))


def test_no_import_runs_up_the_layers():
    upward = []
    for name, path in _modules():
        here = _unit(name)
        for target, line in _imports(path):
            there = _unit(target)
            if there != here and there in LAYER_OF and LAYER_OF[there] >= LAYER_OF[here]:
                upward.append(f"{path.relative_to(PKG.parent)}:{line} imports {target} "
                              f"(layer {LAYER_OF[there]} from layer {LAYER_OF[here]})")
    assert not upward, "\n".join(upward)


def test_the_solvers_meet_only_in_the_builder():
    both = []
    for name, path in _modules():
        if not name.startswith("pcenv.solver."):
            continue
        targets = {t for t, _ in _imports(path)}
        if name.startswith("pcenv.solver.modal"):
            assert "pcenv.solver.reference" not in targets, f"{name} imports the reference solver"
        if {"pcenv.solver.modal", "pcenv.solver.reference"} <= targets:
            both.append(name)
    assert both == ["pcenv.solver.build"]


def test_the_checker_sees_lazy_imports(tmp_path):
    f = tmp_path / "m.py"
    f.write_text("def f():\n    from pcenv.envs import x\n    import pcenv.cli\n")
    assert [t for t, _ in _imports(f)] == ["pcenv.envs", "pcenv.cli"]
