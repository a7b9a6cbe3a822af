"""The package's layers: what each folder may import, and the old module paths.

Read from the source (the AST of each module's imports), so that a new import that
runs a layer the wrong way fails here rather than in a review.
"""

from __future__ import annotations

import ast
import importlib
import warnings
from pathlib import Path

import pytest

import sea_impedance
from sea_impedance._compat import MOVED

PACKAGE = Path(sea_impedance.__file__).parent

# What each layer may import at module level (besides itself and the package root's
# errors, _validation and version).
ALLOWED = {
    "lti": set(),
    "model": set(),
    "synthesis": {"lti"},
    "loop": {"lti", "model", "synthesis"},
    "analysis": {"lti", "model", "synthesis", "loop"},
    "design": {"lti", "model", "synthesis", "loop", "analysis"},
    "identify": {"lti", "model", "synthesis", "loop", "analysis"},
    "deploy": {"lti", "model", "synthesis", "loop", "analysis", "design"},
    "report": {"lti", "model", "synthesis", "loop", "analysis", "design"},
    "workflows": {"lti", "model", "synthesis", "loop", "analysis", "design", "identify",
                  "deploy", "report"},
    "cli": {"lti", "model", "synthesis", "loop", "analysis", "design", "identify", "deploy",
            "report", "workflows"},
}
ROOT_HELPERS = {"errors", "_validation", "version"}


def _imports(path: Path, *, top_level_only: bool) -> list[str]:
    """The sea_impedance modules a file imports, as dotted names under the package."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    here = path.relative_to(PACKAGE).with_suffix("").parts
    package = here[:-1]
    nodes = tree.body if top_level_only else list(ast.walk(tree))
    found = []
    for node in nodes:
        if isinstance(node, ast.If) and top_level_only:
            continue                                   # TYPE_CHECKING blocks
        if isinstance(node, ast.ImportFrom) and node.level:
            base = package[:len(package) - (node.level - 1)]
            target = ".".join((*base, node.module)) if node.module else ".".join(base)
            found.append(target)
        elif isinstance(node, ast.ImportFrom) and (node.module or "").startswith("sea_impedance"):
            found.append(node.module.removeprefix("sea_impedance").lstrip("."))
    return found


def _layer_files(layer: str) -> list[Path]:
    return sorted((PACKAGE / layer).rglob("*.py"))


@pytest.mark.parametrize("layer", sorted(ALLOWED))
def test_each_layer_imports_only_the_layers_below_it(layer):
    allowed = ALLOWED[layer] | {layer} | ROOT_HELPERS
    wrong = {}
    for path in _layer_files(layer):
        for target in _imports(path, top_level_only=True):
            if target.split(".")[0] not in allowed:
                wrong.setdefault(path.name, []).append(target)
    assert not wrong, f"{layer}/ imports above itself: {wrong}"


def test_generic_synthesis_and_lti_import_no_sea_code_even_inside_functions():
    for layer, allowed in (("synthesis", {"synthesis", "lti"}), ("lti", {"lti"})):
        for path in _layer_files(layer):
            for target in _imports(path, top_level_only=False):
                assert target.split(".")[0] in allowed | ROOT_HELPERS, (path, target)


def test_numerics_import_no_drawing_at_module_level():
    for layer in ("lti", "model", "synthesis", "loop", "analysis", "design", "identify"):
        for path in _layer_files(layer):
            tree = ast.parse(path.read_text(encoding="utf-8"))
            for node in tree.body:
                if isinstance(node, (ast.Import, ast.ImportFrom)):
                    names = ([a.name for a in node.names] if isinstance(node, ast.Import)
                             else [node.module or ""])
                    assert not any(n.startswith("matplotlib") for n in names), path
            assert not any(t.startswith("report") for t in _imports(path, top_level_only=True)), path


def test_only_the_command_line_touches_argparse():
    """The design request is declared once (workflows.request); the command line alone
    turns it into argparse options, anywhere in a module (inside functions too)."""
    users = []
    for path in sorted(PACKAGE.rglob("*.py")):
        if path.relative_to(PACKAGE).parts[0] == "cli":
            continue
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            names = ([a.name for a in node.names] if isinstance(node, ast.Import) else
                     [node.module or ""] if isinstance(node, ast.ImportFrom) else [])
            if any(n.split(".")[0] == "argparse" for n in names):
                users.append(str(path.relative_to(PACKAGE)))
    assert users == []


def test_the_package_root_holds_only_the_helpers_every_layer_shares():
    modules = sorted(p.name for p in PACKAGE.glob("*.py"))
    assert modules == ["__init__.py", "_compat.py", "_validation.py", "errors.py", "version.py"]


@pytest.mark.parametrize("old", sorted(MOVED))
def test_an_old_module_path_gives_the_moved_module_with_a_warning(old):
    new = importlib.import_module(f"sea_impedance.{MOVED[old]}")
    name = f"sea_impedance.{old}"
    saved = importlib.sys.modules.pop(name, None)
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            module = importlib.import_module(name)
        assert module is new
        assert any(issubclass(w.category, DeprecationWarning)
                   and f"moved to sea_impedance.{MOVED[old]}" in str(w.message) for w in caught)
    finally:
        if saved is not None:
            importlib.sys.modules[name] = saved


def test_the_packages_that_were_modules_keep_their_names():
    from sea_impedance.analysis import passivity
    from sea_impedance.analysis.frequency import passivity as moved
    from sea_impedance.design import design_impedance_controller
    from sea_impedance.design.mixed import design_impedance_controller as moved_design

    assert passivity is moved and design_impedance_controller is moved_design


def test_the_old_discretize_path_warns_and_leaves_the_packages_function_in_place():
    """``sea_impedance.deploy.discretize`` is both the old module path and the function the
    package re-exports; importing the old path must not replace the function."""
    import sea_impedance.deploy as deploy
    from sea_impedance.lti import discretize as moved

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        importlib.import_module("sea_impedance.deploy.discretize")
        from sea_impedance.deploy.discretize import DiscreteController, minimum_rate_hz
    assert DiscreteController is moved.DiscreteController
    assert minimum_rate_hz is moved.minimum_rate_hz
    assert any(issubclass(w.category, DeprecationWarning)
               and "moved to sea_impedance.lti.discretize" in str(w.message) for w in caught)
    assert deploy.discretize is moved.discretize


def _module_graph() -> dict[str, set[str]]:
    """Each module's imports of other package modules: at module level, in TYPE_CHECKING
    blocks and inside functions (``from . import file`` names the module ``file``)."""
    modules = {".".join(p.relative_to(PACKAGE).with_suffix("").parts): p
               for p in PACKAGE.rglob("*.py")}

    def module_of(dotted: str) -> str | None:
        while dotted and dotted not in modules:
            dotted = dotted.rpartition(".")[0]     # "loop.physical.as_controller" -> module
        return dotted or None

    graph: dict[str, set[str]] = {}
    for name, path in modules.items():
        here = name.split(".")
        package = here[:-1] if here[-1] != "__init__" else here[:-1]
        targets = set()
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if not isinstance(node, ast.ImportFrom):
                continue
            if node.level:
                base = ".".join(package[:len(package) - (node.level - 1)])
                dotted = ".".join(x for x in (base, node.module) if x)
            elif (node.module or "").startswith("sea_impedance"):
                dotted = node.module.removeprefix("sea_impedance").lstrip(".")
            else:
                continue
            for alias in node.names:
                found = module_of(f"{dotted}.{alias.name}" if dotted else alias.name)
                if found is None or found.endswith("__init__") and dotted:
                    found = module_of(dotted)
                if found and found != name and not found.endswith("__init__") \
                        and found.rpartition(".")[2] != "__init__":
                    targets.add(found)
        graph[name] = targets
    return graph


def test_no_two_modules_import_each_other_even_for_types_or_inside_functions():
    # A cycle of imports (module level, TYPE_CHECKING blocks, or inside functions) ties
    # modules that can then not be read, tested or moved apart. A package's __init__, which
    # only hands its modules' names on, is left out.
    graph = _module_graph()
    state: dict[str, int] = {}
    cycles: list[list[str]] = []

    def visit(node: str, stack: list[str]) -> None:
        state[node] = 1
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == 1:
                cycles.append(stack[stack.index(nxt):] + [nxt])
            elif nxt not in state:
                visit(nxt, [*stack, nxt])
        state[node] = 2

    for node in sorted(graph):
        if node not in state:
            visit(node, [node])
    assert not cycles, cycles
    # the graph is read: the design value imports its provenance, the file its value
    assert "design.provenance" in graph["design.value"]
    assert "design.value" in graph["design.file"]
