"""The public API is typed and its documented entry points say what each argument is.

Public: every function and method of the package whose name has no leading underscore (constructors
and `__call__` included). Each must annotate every argument and its return (mypy checks the bodies in
`.ci/run`). The entry points the README shows must also document every argument with `:param name:`.
"""

from __future__ import annotations

import ast
import importlib
import inspect
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "vts_rl"

# the functions the README's examples call (module, qualified name)
ENTRY_POINTS = [
    ("vts_rl.analysis", "antiresonance_stiffness"), ("vts_rl.analysis", "second_mode_stiffness"),
    ("vts_rl.analysis", "natural_frequencies"), ("vts_rl.analysis", "motion_power"),
    ("vts_rl.analysis", "optimal_stiffness"), ("vts_rl.analysis", "best_constant_stiffness"),
    ("vts_rl.analysis", "clamp_stiffness"),
    ("vts_rl.references", "make_reference"),
    ("vts_rl.envs.vector", "make_sb3_vec_env"),
    ("vts_rl.baselines", "FeedbackLinearizationPolicy.__init__"), ("vts_rl.baselines", "ControllerPolicy.__init__"),
    ("vts_rl.baselines", "Controller.stiffness_command"), ("vts_rl.baselines", "Controller.torque"),
    ("vts_rl.evaluation", "run_episode"),
    ("vts_rl.optimal", "solve"), ("vts_rl.optimal", "replay"), ("vts_rl.optimal", "integrate_independently"),
    ("vts_rl.agents", "load_agent"),
    ("vts_rl.benchmark.suite", "load_suite"), ("vts_rl.benchmark.run", "run_suite"),
    ("vts_rl.benchmark.report", "write_report"),
    ("vts_rl.training.config", "load_config"), ("vts_rl.training.runner", "train"), ("vts_rl.training.tune", "tune"),
    ("vts_rl.figures", "write_figures"),
]


def _public_functions():
    for path in sorted(PACKAGE.rglob("*.py")):
        tree = ast.parse(path.read_text(encoding="utf-8"))

        def visit(body, prefix, in_class):
            for node in body:
                if isinstance(node, ast.ClassDef) and not node.name.startswith("_"):
                    yield from visit(node.body, f"{prefix}{node.name}.", True)
                elif isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                    if node.name.startswith("_") and node.name not in ("__init__", "__call__"):
                        continue
                    yield path.relative_to(PACKAGE.parent), prefix + node.name, node, in_class

        yield from visit(tree.body, "", False)


def _unannotated(node, in_class):
    args = node.args.posonlyargs + node.args.args + node.args.kwonlyargs
    if in_class and args and args[0].arg in ("self", "cls"):
        args = args[1:]
    missing = [a.arg for a in args if a.annotation is None]
    missing += ["*" + a.arg for a in (node.args.vararg, node.args.kwarg) if a is not None and a.annotation is None]
    if node.returns is None:
        missing.append("return")
    return missing


def test_every_public_function_is_annotated():
    found = list(_public_functions())
    assert len(found) > 250  # the scan sees the package
    bad = [f"{path}:{node.lineno} {name}: {', '.join(missing)}" for path, name, node, in_class in found
           if (missing := _unannotated(node, in_class))]
    assert not bad, "unannotated:\n" + "\n".join(bad)


def test_the_scan_catches_a_missing_annotation():
    node = ast.parse("def f(x, y: int) -> int:\n    return y\n").body[0]
    assert _unannotated(node, False) == ["x"]
    node = ast.parse("def g(self, *a: int, **k):\n    pass\n").body[0]
    assert _unannotated(node, True) == ["*k", "return"]


@pytest.mark.parametrize("module, qualname", ENTRY_POINTS)
def test_entry_points_document_every_argument(module, qualname):
    obj = owner = importlib.import_module(module)
    for part in qualname.split("."):
        owner, obj = obj, getattr(obj, part)
    obj = getattr(obj, "py_func", obj)  # a compiled function: its Python source
    doc = inspect.getdoc(obj) or ""
    if qualname.endswith("__init__"):  # SB3's habit: a class documents its constructor's arguments
        doc = (owner.__doc__ or "") + "\n" + (obj.__doc__ or "")
    names = [n for n, p in inspect.signature(obj).parameters.items()
             if n not in ("self", "cls") and p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD)]
    undocumented = [n for n in names if f":param {n}:" not in doc]
    assert not undocumented, f"{module}.{qualname}: no ':param' for {undocumented}"
