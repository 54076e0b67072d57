"""The shape the house keeps: short functions; evaluation in one runner, one writer, a module per task."""

from __future__ import annotations

import ast

from tests.conftest import REPO

MAX_LINES = 60


def test_no_function_is_longer_than_sixty_lines():
    long = []
    for path in sorted((REPO / "lfd").rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                n = node.end_lineno - node.lineno + 1
                if n > MAX_LINES:
                    long.append(f"{path.relative_to(REPO)}:{node.lineno} {node.name} ({n} lines)")
    assert not long, "split these into named steps:\n" + "\n".join(long)


def test_every_task_has_an_env_and_a_task_module_and_one_trial_loop():
    import lfd.envs
    from lfd.eval.runner import TASKS

    assert set(lfd.envs.ENVS.names()) == set(TASKS.names())
    for task in TASKS.names():
        assert (REPO / "lfd" / "envs" / f"{task}.py").is_file() and (REPO / "lfd" / "eval" / f"{task}.py").is_file()
    loops = sorted({str(p.relative_to(REPO)) for p in (REPO / "lfd").rglob("*.py")
                    for node in ast.walk(ast.parse(p.read_text())) if isinstance(node, (ast.While, ast.For))
                    and any(isinstance(c, ast.Call) and getattr(c.func, "attr", "") == "act" for c in ast.walk(node))})
    assert loops == ["lfd/eval/runner.py"], f"a trial loop outside the runner: {loops}"
