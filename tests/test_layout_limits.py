"""No module of facesim is over about 600 lines, and no class over about 300.

The classes that were already past the class limit when the limit was set (outside the
core: the physics world, the conveyor's pushes and the plan view) are held at their
size: they may shrink, never grow, and leave the list once they fit.
"""

from __future__ import annotations

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "facesim"
MODULE_LINES = 600
CLASS_LINES = 300
#: Classes past CLASS_LINES, by ``module:Class``, with the most lines each may have.
OVERSIZED = {
    "physics/face.py:FaceWorld": 302,
    "physics/conveyor.py:ConveyorPushes": 335,
    "viz/plan_view.py:PlanView": 446,
}


def _classes() -> dict[str, int]:
    """Each class's length in lines, by ``module:Class``."""
    found: dict[str, int] = {}
    for path in PACKAGE.rglob("*.py"):
        module = path.relative_to(PACKAGE).as_posix()
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ClassDef):
                found[f"{module}:{node.name}"] = node.end_lineno - node.lineno + 1
    return found


def test_no_module_is_over_the_line_limit() -> None:
    lengths = {
        p.relative_to(PACKAGE).as_posix(): len(p.read_text(encoding="utf-8").splitlines())
        for p in PACKAGE.rglob("*.py")
    }
    assert len(lengths) > 100 and max(lengths.values()) > 400  # it did read the package
    over = {name: n for name, n in lengths.items() if n > MODULE_LINES}
    assert over == {}, f"split these modules (at most {MODULE_LINES} lines): {over}"


def test_no_class_is_over_the_line_limit() -> None:
    classes = _classes()
    assert classes["sim/simulation.py:Simulation"] > 100  # it did measure the core
    over = {name: n for name, n in classes.items() if n > OVERSIZED.get(name, CLASS_LINES)}
    assert over == {}, f"split these classes (at most {CLASS_LINES} lines): {over}"
    fitting = [name for name, limit in OVERSIZED.items() if classes.get(name, 0) <= CLASS_LINES]
    assert fitting == [], f"these now fit: take them off OVERSIZED: {fitting}"


def test_the_core_simulation_is_a_package_of_small_modules() -> None:
    core = sorted((PACKAGE / "sim").glob("*.py"))
    assert not (PACKAGE / "sim.py").exists()
    assert len(core) >= 8
    assert all(len(p.read_text(encoding="utf-8").splitlines()) <= 400 for p in core)
