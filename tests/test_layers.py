"""Who may import whom (docs/architecture.md): lower layers never import higher ones and
library code never imports the CLI. Read from the source with ast, every import counted
(module level and inside functions)."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src" / "igprm"


def imports_of(path: Path) -> set[str]:
    """The igprm modules a source file imports (``from igprm.x import y`` gives igprm.x and
    igprm.x.y: y may be a submodule)."""
    out: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names if a.name.startswith("igprm")}
        elif isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("igprm") and not node.level:
            out.add(node.module)
            out |= {f"{node.module}.{a.name}" for a in node.names}
    return out


def module_files(package: str) -> list[Path]:
    base = SRC.joinpath(*package.split(".")[1:])
    return sorted(base.rglob("*.py")) if base.is_dir() else [base.with_suffix(".py")]


def _under(name: str, prefixes: tuple[str, ...]) -> bool:
    return any(name == p or name.startswith(p + ".") for p in prefixes)


#: package -> the igprm modules it may import (besides itself).
ALLOWED: dict[str, tuple[str, ...]] = {
    "igprm.planning": ("igprm.grid", "igprm.costmap", "igprm.errors"),
    "igprm.reading": ("igprm.reading", "igprm.errors", "igprm.embed", "igprm.envs", "igprm.lazy",
                      "igprm.understanding", "igprm.instructions", "igprm.hashing", "igprm.support"),
}


@pytest.mark.parametrize("package", sorted(ALLOWED))
def test_lower_layers_import_only_what_they_may(package):
    bad = []
    for path in module_files(package):
        for name in imports_of(path):
            if not _under(name, (package, *ALLOWED[package])):
                bad.append(f"{path.relative_to(SRC)} imports {name}")
    assert not bad, "\n".join(bad)


def test_library_code_never_imports_the_cli():
    bad = []
    for path in sorted(SRC.rglob("*.py")):
        rel = path.relative_to(SRC)
        if rel.parts[0] == "commands" or rel.name == "cli.py":
            continue
        bad += [f"{rel} imports {n}" for n in imports_of(path) if _under(n, ("igprm.commands", "igprm.cli"))]
    assert not bad, "\n".join(bad)


def test_nothing_below_the_drop_in_planner_imports_it():
    lower = ("planning", "model", "reading", "regions", "envs", "embed", "understanding", "instructions")
    bad = []
    for sub in lower:
        for path in module_files(f"igprm.{sub}"):
            bad += [f"{path.relative_to(SRC)} imports {n}" for n in imports_of(path)
                    if _under(n, ("igprm.dropin", "igprm.pipeline", "igprm.serve"))]
    assert not bad, "\n".join(bad)
