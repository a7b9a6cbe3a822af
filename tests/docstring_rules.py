"""What every public name's docstring must hold, and how far the package is from it.

The public names are those in the ``__all__`` of every public module (no part of its
dotted name starts with ``_``) that the module defines itself, and the public methods of
those classes. The rules, in numpydoc's sections:

- every name has a docstring with a one-line summary;
- a function or method documents every parameter of its signature under Parameters, and
  nothing that is not one (``*args``/``**kwargs`` as ``*args``/``**kwargs``);
- a dataclass documents every field under Parameters or Attributes;
- a function or method that returns something has Returns (or Yields);
- a function or method whose own body raises one of the package's errors names it under
  Raises;
- a public function or class (not a method) has an Examples section (the doctests of
  ``tests/test_doctests.py`` run them);
- no ``Any`` in a public signature (``**options: Any`` passed on to another callable
  excepted); a ``typing.Protocol``'s constructor is not checked.

``python tests/docstring_rules.py`` prints the coverage figures and the names that miss
each rule.
"""

from __future__ import annotations

import ast
import dataclasses
import importlib
import inspect
import pkgutil
import re
import sys
import textwrap
import typing
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field

from numpydoc.docscrape import NumpyDocString

import sea_impedance
from sea_impedance import errors

PACKAGE_ERRORS = frozenset(
    name for name, value in vars(errors).items()
    if inspect.isclass(value) and issubclass(value, errors.SeaImpedanceError))


@dataclass(frozen=True)
class PublicName:
    """One public function, class or method, with what its docstring misses."""

    path: str  # dotted, e.g. sea_impedance.model.plant.G1
    kind: str  # "function", "class" or "method"
    missing: tuple[str, ...] = field(default=())
    sections: frozenset[str] = field(default=frozenset())
    any_parameters: int = 0


def public_modules() -> list[str]:
    """The dotted names of the package's public modules, sorted."""
    names = []
    for info in pkgutil.walk_packages(sea_impedance.__path__, "sea_impedance."):
        parts = info.name.split(".")[1:]
        if any(part.startswith("_") for part in parts):
            continue
        names.append(info.name)
    return sorted(names)


def _own_names(module) -> Iterator[tuple[str, object]]:
    for name in getattr(module, "__all__", ()):
        value = getattr(module, name, None)
        if (inspect.isfunction(value) or inspect.isclass(value)) and \
                value.__module__ == module.__name__:
            yield name, value


def _methods(cls) -> Iterator[tuple[str, Callable]]:
    for name, value in vars(cls).items():
        if name.startswith("_"):
            continue
        if isinstance(value, (staticmethod, classmethod)):
            value = value.__func__
        if inspect.isfunction(value):
            yield name, value


def _documented(doc: NumpyDocString, *sections: str) -> set[str]:
    names = set()
    for section in sections:
        for item in doc[section]:
            for part in item.name.split(","):
                part = part.strip()
                if part:
                    names.add(part)
    return names


def _signature_names(func: Callable, *, bound: bool) -> list[str]:
    names = []
    for i, parameter in enumerate(inspect.signature(func).parameters.values()):
        if bound and i == 0:
            continue
        prefix = {inspect.Parameter.VAR_POSITIONAL: "*", inspect.Parameter.VAR_KEYWORD: "**"}
        names.append(prefix.get(parameter.kind, "") + parameter.name)
    return names


def _returns_something(func: Callable) -> bool:
    annotation = inspect.signature(func).return_annotation
    if annotation is inspect.Signature.empty:
        return True
    return annotation not in (None, "None", type(None))


def _raised_package_errors(func: Callable) -> set[str]:
    try:
        source = textwrap.dedent(inspect.getsource(func))
    except (OSError, TypeError):
        return set()
    tree = ast.parse(source)
    raised = set()
    top = tree.body[0]
    for node in ast.walk(top):
        # Only the function's own body: a nested def raises for its own caller.
        if isinstance(node, ast.Raise) and node.exc is not None:
            exc = node.exc.func if isinstance(node.exc, ast.Call) else node.exc
            name = exc.attr if isinstance(exc, ast.Attribute) else getattr(exc, "id", None)
            if name in PACKAGE_ERRORS:
                raised.add(name)
    return raised


def _any_parameters(func: Callable) -> int:
    """The parameters (and return) typed ``Any``; ``**options: Any`` forwarded on is allowed."""
    try:
        hints = typing.get_type_hints(func)
    except Exception:  # noqa: BLE001 - an unresolvable hint: read the raw annotations
        hints = dict(getattr(func, "__annotations__", {}))
    forwarded = {p.name for p in inspect.signature(func).parameters.values()
                 if p.kind in (inspect.Parameter.VAR_POSITIONAL, inspect.Parameter.VAR_KEYWORD)}
    return sum(1 for name, value in hints.items()
               if name not in forwarded and (value is typing.Any or value == "Any"))


def _check_callable(func: Callable, doc: NumpyDocString, *, bound: bool,
                    fields: list[str] | None = None) -> list[str]:
    missing = []
    documented = _documented(doc, "Parameters", "Other Parameters", "Attributes")
    expected = fields if fields is not None else _signature_names(func, bound=bound)
    undocumented = [name for name in expected if name.lstrip("*") not in
                    {d.lstrip("*") for d in documented}]
    if undocumented:
        missing.append(f"Parameters: {', '.join(undocumented)}")
    if fields is None:
        extra = sorted(d for d in _documented(doc, "Parameters")
                       if d.lstrip("*") not in {e.lstrip("*") for e in expected})
        if extra:
            missing.append(f"Parameters not in the signature: {', '.join(extra)}")
        if _returns_something(func) and not (doc["Returns"] or doc["Yields"]):
            missing.append("Returns")
    raised = _raised_package_errors(func)
    named = {item.type.strip() or item.name.strip() for item in doc["Raises"]}
    named = {re.sub(r"^.*\.", "", n) for n in named}
    if raised - named:
        missing.append(f"Raises: {', '.join(sorted(raised - named))}")
    return missing


def _sections(doc: NumpyDocString) -> frozenset[str]:
    return frozenset(name for name in ("Parameters", "Returns", "Raises", "References",
                                       "Examples", "Attributes") if doc[name])


def _parse(obj) -> tuple[NumpyDocString | None, str | None]:
    text = inspect.getdoc(obj) if obj.__doc__ else None
    if not text or not text.strip():
        return None, "docstring"
    try:
        return NumpyDocString(text), None
    except Exception as exc:  # noqa: BLE001 - numpydoc's parse errors name the section
        return None, f"numpydoc parse: {exc}"


def check_name(path: str, obj, kind: str) -> PublicName:
    """The rules of this module applied to one public function, class or method."""
    doc, problem = _parse(obj)
    if doc is None:
        return PublicName(path, kind, (problem or "docstring",))
    missing = []
    if not doc["Summary"]:
        missing.append("summary")
    if inspect.isclass(obj):
        if dataclasses.is_dataclass(obj):
            fields = [f.name for f in dataclasses.fields(obj) if f.init]
            missing += _check_callable(obj.__init__, doc, bound=True, fields=fields)
        elif getattr(obj, "_is_protocol", False):
            pass  # a Protocol is a type to satisfy, not to construct
        elif obj.__init__ is not object.__init__ and "__init__" in vars(obj):
            missing += _check_callable(obj.__init__, doc, bound=True)
        func = obj.__init__ if "__init__" in vars(obj) else None
    else:
        missing += _check_callable(obj, doc, bound=kind == "method" and not
                                   isinstance(inspect.getattr_static(
                                       _owner(path), path.rsplit(".", 1)[1], None), staticmethod))
        func = obj
    if kind != "method" and not doc["Examples"]:
        missing.append("Examples")
    any_count = _any_parameters(func) if func is not None else 0
    if any_count:
        missing.append(f"Any in the signature ({any_count})")
    return PublicName(path, kind, tuple(missing), _sections(doc), any_count)


_OWNERS: dict[str, type] = {}


def _owner(path: str) -> type:
    return _OWNERS[path.rsplit(".", 1)[0]]


def public_names() -> list[PublicName]:
    """Every public name of the package, checked."""
    results = []
    for module_name in public_modules():
        module = importlib.import_module(module_name)
        for name, value in _own_names(module):
            path = f"{module_name}.{name}"
            if inspect.isclass(value):
                _OWNERS[path] = value
                results.append(check_name(path, value, "class"))
                for method_name, method in _methods(value):
                    results.append(check_name(f"{path}.{method_name}", method, "method"))
            else:
                results.append(check_name(path, value, "function"))
    return results


def coverage_table(results: list[PublicName]) -> str:
    """The figures: names, and how many have each section and meet every rule."""
    top = [r for r in results if r.kind != "method"]
    lines = [f"public functions and classes: {len(top)}; public methods: "
             f"{len(results) - len(top)}"]
    for section in ("Parameters", "Returns", "Raises", "References", "Examples"):
        lines.append(f"  with {section}: {sum(section in r.sections for r in top)} of {len(top)}")
    lines.append(f"  meeting every rule: {sum(not r.missing for r in top)} of {len(top)}; "
                 f"methods: {sum(not r.missing for r in results if r.kind == 'method')} of "
                 f"{len(results) - len(top)}")
    lines.append(f"  parameters typed Any: {sum(r.any_parameters for r in results)}")
    return "\n".join(lines)


if __name__ == "__main__":
    found = public_names()
    print(coverage_table(found))
    if "-v" in sys.argv:
        for item in found:
            if item.missing:
                print(f"{item.path}: {'; '.join(item.missing)}")
