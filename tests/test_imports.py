"""Every lfd module imports on its own, and lfd's module-level imports form no cycle.

The static check reads each module's import statements (with `ast`) that run when the module is
imported: those at the top level, in its `if`/`try`/`with` blocks and class bodies, not in
functions, not under `if TYPE_CHECKING:`.  An edge goes to the module named (`from a import b`:
to `a.b` when that is a module, else to `a`), and to every package above it that the importer does
not sit in, since importing `a.b.c` first runs `a/__init__.py` and `a/b/__init__.py`.  A package's
`__init__` importing its own modules (the registry pattern: registry in base.py, implementations
imported by the package) is therefore no cycle, while a module outside the package that the package
imports back is.
"""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "lfd"


def _module_files() -> dict[str, Path]:
    out = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = path.relative_to(ROOT).with_suffix("").parts
        out[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    return out


MODULES = _module_files()


def _runs_at_import(body: list[ast.stmt]):
    """The statements of a block that run when the module is imported, nested blocks included."""
    for node in body:
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            continue
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            yield from _runs_at_import(node.orelse)
            continue
        yield node
        for field in ("body", "orelse", "finalbody"):
            yield from _runs_at_import(getattr(node, field, []) or [])
        for handler in getattr(node, "handlers", []) or []:
            yield from _runs_at_import(handler.body)


def _imported(name: str, path: Path) -> set[str]:
    """lfd modules that importing `name` imports (the modules named, see the module docstring)."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    named = set()
    for node in _runs_at_import(ast.parse(path.read_text(), str(path)).body):
        if isinstance(node, ast.Import):
            named |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[:len(package.split(".")) - node.level + 1]
                base = ".".join(anchor + ([base] if base else []))
            named |= {f"{base}.{a.name}" if f"{base}.{a.name}" in MODULES else base for a in node.names}
    out = set()
    for mod in named:
        if mod != "lfd" and not mod.startswith("lfd."):
            continue
        parts = mod.split(".")
        for k in range(1, len(parts) + 1):
            target = ".".join(parts[:k])
            inside = name == target or name.startswith(target + ".")   # the importer's own packages
            if target in MODULES and (k == len(parts) or not inside) and target != name:
                out.add(target)
    return out


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components with more than one module (Tarjan), each as a sorted list."""
    index, low, stack, on_stack, out = {}, {}, [], set(), []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def _path_in(comp: list[str], graph: dict[str, set[str]]) -> list[str]:
    """One cycle through the component's first module, for the failure message."""
    start, members = comp[0], set(comp)
    prev, frontier = {start: None}, [start]
    while frontier:
        nxt = []
        for v in frontier:
            for w in sorted(graph[v] & members):
                if w == start:
                    path = [v]
                    while prev[path[-1]] is not None:
                        path.append(prev[path[-1]])
                    return path[::-1] + [start]
                if w not in prev:
                    prev[w] = v
                    nxt.append(w)
        frontier = nxt
    return comp


def test_the_static_cycle_check_sees_a_cycle(tmp_path):
    graph = {"lfd.a": {"lfd.b"}, "lfd.b": {"lfd.c"}, "lfd.c": {"lfd.a"}, "lfd.d": {"lfd.a"}}
    (comp,) = _cycles(graph)
    assert comp == ["lfd.a", "lfd.b", "lfd.c"] and _path_in(comp, graph) == ["lfd.a", "lfd.b", "lfd.c", "lfd.a"]


def test_module_level_imports_form_no_cycle():
    graph = {name: _imported(name, path) for name, path in MODULES.items()}
    cycles = [f"{' -> '.join(_path_in(c, graph))}   (all of: {', '.join(c)})" for c in _cycles(graph)]
    assert not cycles, "import cycles among lfd modules:\n" + "\n".join(cycles)


CHILDREN = r"""
import importlib, json, os, sys, traceback
for mod in json.loads(sys.argv[1]):          # third-party modules lfd imports at module level
    try:
        importlib.import_module(mod)
    except Exception:
        pass
failed = {}
for name in json.loads(sys.argv[2]):
    r, w = os.pipe()
    pid = os.fork()
    if pid == 0:                             # a child with no lfd module loaded yet
        os.close(r)
        try:
            importlib.import_module(name)
            code = 0
        except BaseException:
            os.write(w, traceback.format_exc()[-2000:].encode())
            code = 1
        os._exit(code)
    os.close(w)
    msg = b"".join(iter(lambda: os.read(r, 65536), b""))
    os.close(r)
    if os.waitpid(pid, 0)[1] != 0:
        failed[name] = msg.decode(errors="replace")
print(json.dumps(failed))
"""


def _third_party() -> list[str]:
    """Top-level names of the non-lfd modules that lfd modules import when imported."""
    out = set()
    for path in MODULES.values():
        for node in _runs_at_import(ast.parse(path.read_text(), str(path)).body):
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else \
                [node.module] if isinstance(node, ast.ImportFrom) and node.module and not node.level else []
            out |= {n.split(".")[0] for n in names if n.split(".")[0] not in ("lfd", "__future__")}
    return sorted(out)


@pytest.mark.slow
def test_every_module_imports_alone():
    """Each lfd module imported first, in a child forked from an interpreter that has loaded the
    third-party libraries lfd uses but no lfd module (a cycle fails only when one of its modules
    is imported first; forking saves each child the interpreter's start and torch's import)."""
    import json

    r = subprocess.run([sys.executable, "-c", CHILDREN, json.dumps(_third_party()), json.dumps(sorted(MODULES))],
                       cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-3000:]
    failed = json.loads(r.stdout.strip().splitlines()[-1])
    assert not failed, "\n".join(f"import {n} failed:\n{m}" for n, m in failed.items())
