"""Write the reference pages: one per public module of ``sea_impedance``.

A module is public when no part of its dotted name starts with ``_``. Its page holds the
module docstring, a summary table of its ``__all__`` and, for each name the module
defines itself, the full numpydoc entry; a name it re-exports links to the module that
defines it. A package's page also lists its modules. The pages are rewritten on every
build (``docs/api/`` is not kept in git), so a new module gets its page without an edit.
"""

from __future__ import annotations

import ast
import importlib
import inspect
import pkgutil
from pathlib import Path

import sea_impedance

PACKAGE = "sea_impedance"


def public_modules() -> list[str]:
    """The dotted names of the package's public modules, the package itself first."""
    names = [PACKAGE]
    for info in pkgutil.walk_packages(sea_impedance.__path__, PACKAGE + "."):
        if not any(part.startswith("_") for part in info.name.split(".")[1:]):
            names.append(info.name)
    return sorted(names)


def _summary(value: object) -> str:
    doc = inspect.getdoc(value) or ""
    first = doc.strip().split("\n\n")[0].replace("\n", " ").strip()
    return first.replace("|", "\\|")


def _defined_in(module_name: str, value: object) -> str | None:
    """The module that defines a function or class (None for data)."""
    if inspect.isfunction(value) or inspect.isclass(value):
        return value.__module__
    return None


def _assigned_names(module: object) -> set[str]:
    """The names a module's own source assigns at its top level (its data)."""
    try:
        tree = ast.parse(inspect.getsource(module))  # type: ignore[arg-type]
    except (OSError, TypeError):
        return set()
    names = set()
    for node in tree.body:
        targets = node.targets if isinstance(node, ast.Assign) else \
            [node.target] if isinstance(node, ast.AnnAssign) else []
        names.update(t.id for t in targets if isinstance(t, ast.Name))
    return names


def _title(text: str, mark: str = "=") -> str:
    return f"{text}\n{mark * len(text)}\n"


def _table(rows: list[tuple[str, str]]) -> list[str]:
    lines = [".. list-table::", "   :widths: 30 70", ""]
    for name, summary in rows:
        lines += [f"   * - {name}", f"     - {summary or ' '}"]
    return lines + [""]


def module_page(name: str, modules: list[str]) -> str:
    """The reStructuredText of one module's page."""
    module = importlib.import_module(name)
    lines = [_title(f"``{name}``"), f".. automodule:: {name}", "   :no-members:", ""]
    own, elsewhere, data = [], [], []
    assigned = _assigned_names(module)
    for attr in getattr(module, "__all__", ()):
        value = getattr(module, attr)
        where = _defined_in(name, value)
        if where == name:
            own.append((attr, value))
        elif where is not None:
            elsewhere.append((attr, where, value))
        elif attr in assigned:
            data.append(attr)
    children = [m for m in modules if m.rsplit(".", 1)[0] == name and m != name]
    if children:
        lines += [".. rubric:: Modules", "", ".. toctree::", "   :maxdepth: 1", ""]
        lines += [f"   {child}" for child in children] + [""]
    if own:
        lines += [".. rubric:: Defined here", ""]
        lines += _table([(f":py:obj:`{attr} <{name}.{attr}>`", _summary(value))
                         for attr, value in own])
    if elsewhere:
        lines += [".. rubric:: Also available here", ""]
        lines += _table([(f":py:obj:`{attr} <{where}.{attr}>`", f"from ``{where}``")
                         for attr, where, _ in elsewhere])
    for attr, value in own:
        if inspect.isclass(value):
            lines += [f".. autoclass:: {name}.{attr}", "   :members:", ""]
        else:
            lines += [f".. autofunction:: {name}.{attr}", ""]
    if data:
        lines += [".. rubric:: Data", ""]
        for attr in data:
            value = getattr(module, attr)
            lines += [f".. autodata:: {name}.{attr}"]
            if not isinstance(value, (int, float, str, bool)):
                lines += ["   :no-value:"]
            lines += [""]
    return "\n".join(lines)


def write_pages(out: Path) -> list[str]:
    """Write every module's page into ``out`` (removing stale ones); the module names."""
    out.mkdir(parents=True, exist_ok=True)
    modules = public_modules()
    wanted = {f"{name}.rst" for name in modules}
    for stale in out.glob("*.rst"):
        if stale.name not in wanted:
            stale.unlink()
    for name in modules:
        text = module_page(name, modules)
        path = out / f"{name}.rst"
        if not path.exists() or path.read_text() != text:
            path.write_text(text)
    return modules


def _on_builder_inited(app) -> None:
    write_pages(Path(app.srcdir) / "api")


def _import_target(target: str) -> str | None:
    """The documented path of ``target`` when it names a re-export (``sea_impedance.simulate``)."""
    parts = target.split(".")
    for split in range(len(parts) - 1, 0, -1):
        try:
            value: object = importlib.import_module(".".join(parts[:split]))
        except ImportError:
            continue
        try:
            for attr in parts[split:]:
                value = getattr(value, attr)
        except AttributeError:
            return None
        owner = getattr(value, "__module__", None)
        qualname = getattr(value, "__qualname__", None)
        if owner and qualname and owner.startswith(PACKAGE):
            return f"{owner}.{qualname}"
        return None
    return None


# The object types a role may name (``:func:`discretize``` is the function, not the
# module of that name); ``:obj:`` names any.
_FUNCTIONS = {"function", "method", "staticmethod", "classmethod"}
_ROLE_KINDS = {"func": _FUNCTIONS, "meth": _FUNCTIONS, "class": {"class", "exception"},
               "exc": {"class", "exception"}, "data": {"data", "attribute"},
               "attr": {"attribute", "property", "data"}, "mod": {"module"}}


def _on_missing_reference(app, env, node, contnode):
    """Resolve a reference to a re-exported name, or a short name that is unique.

    ``sea_impedance.design_for_spec`` is documented where it is defined,
    ``sea_impedance.design.spec.design_for_spec``; a docstring may name it either way, or as
    ``design_for_spec`` alone when no other documented object has that name.
    """
    if node.get("refdomain") != "py":
        return None
    from sphinx.util.nodes import make_refnode

    target = node["reftarget"].lstrip("~.")
    objects = env.get_domain("py").objects
    resolved = _import_target(target) if target.startswith(PACKAGE + ".") else None
    if resolved not in objects:
        kinds = _ROLE_KINDS.get(node.get("reftype", "obj"))
        matches = [name for name, entry in objects.items()
                   if name.startswith(PACKAGE + ".") and name.endswith("." + target)
                   and (kinds is None or entry.objtype in kinds)]
        resolved = matches[0] if len(matches) == 1 else None
    if resolved is None:
        return None
    entry = objects[resolved]
    return make_refnode(app.builder, node["refdoc"], entry.docname, entry.node_id, contnode,
                        resolved)


def _drop_type_docstring(app, what, name, obj, options, lines) -> None:
    """A constant without a ``#:`` comment would show its type's docstring (tuple's, dict's)."""
    if what not in ("data", "attribute"):
        return
    own = inspect.getdoc(type(obj)) or ""
    if own and "\n".join(lines).strip().startswith(own.strip().split("\n")[0]):
        lines[:] = []


def _attribute_values_keep_their_description() -> None:
    """numpydoc replaces an Attributes entry's description by the docstring of the value
    when that is callable; for a dataclass field whose default is a type (``kind: type =
    float``) that puts ``float``'s docstring in place of the field's. Only properties and
    methods get numpydoc's link-and-summary treatment here."""
    from numpydoc.docscrape_sphinx import SphinxDocString

    original = SphinxDocString._process_param
    if getattr(original, "_keeps_descriptions", False):
        return

    def process(self, param, desc, fake_autosummary):
        value = getattr(getattr(self, "_obj", None), param.strip(), None)
        if inspect.isclass(value) or inspect.isbuiltin(value):
            fake_autosummary = False
        return original(self, param, desc, fake_autosummary)

    process._keeps_descriptions = True  # type: ignore[attr-defined]
    SphinxDocString._process_param = process


def setup(app):
    _attribute_values_keep_their_description()
    app.connect("builder-inited", _on_builder_inited)
    app.connect("autodoc-process-docstring", _drop_type_docstring)
    app.connect("missing-reference", _on_missing_reference)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
