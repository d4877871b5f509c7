"""Who may import whom (docs/architecture.md): one ordered table of layers, bottom first; a
module may import its own package and the packages of the layers below its own, nothing
else. Read from the source with ast, every import counted (module level, inside functions
and under ``if TYPE_CHECKING``). Also: no import circles between modules, except the one
named type-only circle."""

from __future__ import annotations

import ast
import re
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src" / "igprm"

#: The layers, bottom first: (label as in docs/architecture.md, top-level packages/modules of
#: igprm). A row may import the rows listed before it, never its own row's other members
#: or anything below; "a"/"b"/"c" rows are one layer of the docs split in order.
LAYERS: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("L0a", ("errors",)),
    ("L0b", ("arraycheck",)),
    ("L0c", ("grid", "support", "hashing", "lazy", "maplimits", "costmap")),
    ("L0d", ("kept",)),
    ("L1a", ("mapio", "metrics", "planning", "resample")),
    ("L1b", ("viz",)),
    ("L2a", ("regions",)),
    ("L2b", ("exports",)),
    ("L3", ("instructions",)),
    ("L4", ("reading",)),
    ("L5", ("envs", "embed")),
    ("L6", ("understanding", "dataset")),
    ("L7", ("costs",)),
    ("L8", ("model",)),
    ("L9a", ("dropin", "integrations")),
    ("L9b", ("experiments",)),
    ("L10a", ("serve", "ros")),
    ("L10b", ("bench",)),
    ("L11", ("commands", "cli")),
)
#: Top-level modules that only re-export (lazily); they may import anything.
FACADES: tuple[str, ...] = ("__init__", "pipeline")
#: What library modules may take from the ``igprm`` package itself (already imported).
FROM_PACKAGE: frozenset[str] = frozenset({"__version__"})
#: Packages (or modules) held to less than their layer allows: name -> the only igprm
#: modules it may import besides itself.
NARROWER: dict[str, tuple[str, ...]] = {
    "igprm.planning": ("igprm.grid", "igprm.costmap", "igprm.errors"),
    "igprm.integrations.nav2_route": ("igprm.errors", "igprm.planning", "igprm.support"),
    # the ROS node: the drop-in planner's public entry points, the map rule, the file exports
    "igprm.ros": ("igprm.errors", "igprm.grid", "igprm.maplimits", "igprm.mapio", "igprm.exports", "igprm.regions",
                  "igprm.dropin"),
}
#: ``"module:attr"`` strings (tables imported on first use, like the embedder registry) that
#: name a module above their own layer: (referring module, module named). Known debt, kept
#: visible: the embedder table declares the understanding layer's adapted and mpnet embedders.
UPWARD_NAMES: frozenset[tuple[str, str]] = frozenset({
    ("igprm.embed.registry", "igprm.understanding.registry"),
    ("igprm.embed.registry", "igprm.understanding.encoders"),
})
#: Import circles allowed to remain: each only through ``if TYPE_CHECKING`` imports.
TYPE_ONLY_CIRCLES: tuple[frozenset[str], ...] = (
    frozenset({"igprm.dropin.prepared", "igprm.dropin.result"}),  # result annotates its MapRoadmap
)

ROW: dict[str, int] = {unit: i for i, (_, units) in enumerate(LAYERS) for unit in units}


@dataclass(frozen=True)
class Import:
    target: str          # the igprm module imported (a submodule when ``from pkg import sub``)
    names: tuple[str, ...]
    line: int
    type_only: bool      # under ``if TYPE_CHECKING``


def _modules() -> dict[str, Path]:
    out = {}
    for path in sorted(SRC.rglob("*.py")):
        parts = list(path.relative_to(SRC.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        out[".".join(parts)] = path
    return out


MODULES = _modules()


@lru_cache(maxsize=None)
def imports_of(path: Path) -> list[Import]:
    """Every igprm import of a source file."""
    tree = ast.parse(path.read_text(), str(path))
    type_only: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            type_only |= {id(n) for stmt in node.body for n in ast.walk(stmt)}
    out = []
    for node in ast.walk(tree):
        guarded = id(node) in type_only
        if isinstance(node, ast.Import):
            out += [Import(a.name, (), node.lineno, guarded) for a in node.names if a.name.split(".")[0] == "igprm"]
        elif isinstance(node, ast.ImportFrom):
            assert not node.level, f"{path}: relative import (the scan reads absolute imports only)"
            if not node.module or node.module.split(".")[0] != "igprm":
                continue
            plain = tuple(a.name for a in node.names if f"{node.module}.{a.name}" not in MODULES)
            subs = [f"{node.module}.{a.name}" for a in node.names if f"{node.module}.{a.name}" in MODULES]
            out += [Import(s, (), node.lineno, guarded) for s in subs]
            if plain:
                out.append(Import(node.module, plain, node.lineno, guarded))
    return out


def unit_of(module: str) -> str:
    """The top-level package or module of an igprm module name ("__init__" for igprm)."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "__init__"


def _under(name: str, prefixes: tuple[str, ...]) -> bool:
    return any(name == p or name.startswith(p + ".") for p in prefixes)


def _where(unit: str) -> str:
    return LAYERS[ROW[unit]][0] if unit in ROW else "no layer"


def test_every_module_has_a_layer():
    units = {unit_of(m) for m in MODULES if m != "igprm"}
    missing = sorted(units - set(ROW) - set(FACADES))
    assert not missing, f"place these in LAYERS (and docs/architecture.md): {', '.join(missing)}"


@pytest.mark.parametrize("unit", [u for _, units in LAYERS for u in units])
def test_a_layer_imports_only_the_layers_below(unit):
    """Every package of the table, those not written yet included (no files: nothing to check)."""
    bad = []
    for name, path in MODULES.items():
        if name == "igprm" or unit_of(name) != unit:
            continue
        for imp in imports_of(path):
            target = unit_of(imp.target)
            if target == unit:
                continue
            if target == "__init__" and imp.target == "igprm" and set(imp.names) <= FROM_PACKAGE:
                continue
            if target not in ROW or ROW[target] >= ROW[unit]:
                bad.append(f"{path.relative_to(SRC)}:{imp.line} ({unit}, {_where(unit)}) imports {imp.target}"
                           f"{' ' + ', '.join(imp.names) if imp.target == 'igprm' else ''} "
                           f"({target}, {_where(target)})")
    assert not bad, "\n".join(bad)


@pytest.mark.parametrize("package", sorted(NARROWER))
def test_narrower_packages_import_only_their_list(package):
    bad = []
    for name, path in MODULES.items():
        if not _under(name, (package,)):
            continue
        bad += [f"{path.relative_to(SRC)}:{imp.line} imports {imp.target}" for imp in imports_of(path)
                if not _under(imp.target, (package, *NARROWER[package]))]
    assert not bad, "\n".join(bad)


_TARGET = re.compile(r"^(igprm(?:\.[A-Za-z_]\w*)+):[A-Za-z_]\w*$")


def test_module_names_in_strings_follow_the_layers():
    """A ``"igprm.x.y:attr"`` string (imported on first use) obeys the layers like an import."""
    bad = []
    for name, path in MODULES.items():
        unit = unit_of(name)
        if unit in FACADES:
            continue
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            found = _TARGET.match(node.value) if isinstance(node, ast.Constant) and isinstance(node.value, str) else None
            if found is None or found.group(1) not in MODULES or (name, found.group(1)) in UPWARD_NAMES:
                continue
            target = unit_of(found.group(1))
            if target != unit and (target not in ROW or ROW[target] >= ROW[unit]):
                bad.append(f"{path.relative_to(SRC)}:{node.lineno} ({unit}, {_where(unit)}) names {node.value!r} "
                           f"({target}, {_where(target)})")
    assert not bad, "\n".join(bad)


def test_nothing_imports_the_cli():
    """The CLI is a leaf: no library module and no facade imports it."""
    bad = []
    for name, path in MODULES.items():
        if unit_of(name) in ("commands", "cli"):
            continue
        bad += [f"{path.relative_to(SRC)}:{imp.line} imports {imp.target}" for imp in imports_of(path)
                if _under(imp.target, ("igprm.commands", "igprm.cli"))]
    assert not bad, "\n".join(bad)


def _circles(edges: dict[str, set[str]]) -> list[frozenset[str]]:
    """The strongly connected components of more than one module (Tarjan, iterative)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    out = []
    for root in edges:
        if root in index:
            continue
        work = [(root, iter(sorted(edges[root])))]
        index[root] = low[root] = len(index)
        stack.append(root)
        on_stack.add(root)
        while work:
            node, children = work[-1]
            child = next(children, None)
            if child is not None:
                if child not in index:
                    index[child] = low[child] = len(index)
                    stack.append(child)
                    on_stack.add(child)
                    work.append((child, iter(sorted(edges[child]))))
                elif child in on_stack:
                    low[node] = min(low[node], index[child])
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[node])
            if low[node] == index[node]:
                comp = set()
                while True:
                    member = stack.pop()
                    on_stack.discard(member)
                    comp.add(member)
                    if member == node:
                        break
                if len(comp) > 1:
                    out.append(frozenset(comp))
    return out


def _graph(*, with_type_only: bool) -> dict[str, set[str]]:
    return {name: {imp.target for imp in imports_of(path)
                   if imp.target in MODULES and imp.target != name and (with_type_only or not imp.type_only)}
            for name, path in MODULES.items()}


def test_no_import_circles_but_the_one_type_only():
    hard = _circles(_graph(with_type_only=False))
    assert not hard, "import circles: " + "; ".join(" <-> ".join(sorted(c)) for c in hard)
    typed = [c for c in _circles(_graph(with_type_only=True)) if c not in TYPE_ONLY_CIRCLES]
    assert not typed, "type-only import circles beyond the allowed one: " + "; ".join(
        " <-> ".join(sorted(c)) for c in typed)
    assert len(TYPE_ONLY_CIRCLES) <= 1


def test_the_cycle_finder_finds_circles():
    assert _circles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [frozenset("abc")]
    assert _circles({"a": {"b"}, "b": set()}) == []
