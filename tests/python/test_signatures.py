"""The signatures the docstrings spell out hold to the real ones: every keyword default a docstring
(or a class's docstring) writes on its first line equals the default the call really has (the
compiled functions' defaults are read off the C++ option structs, bindings/python/src). A default
changed in C++, or in Python, without its docstring fails here."""

import ast
import inspect
import math
import re

import pytest

import sightline


def _defaults(signature_text):
    """{keyword: default} of a signature "name(a, b=1, *, c='x') -> ..." (annotations allowed)."""
    match = re.match(r"\s*[\w.]+\((.*)\)(\s*->.*)?$", signature_text)
    if not match:
        return None
    try:
        tree = ast.parse(f"def f({match[1]}): pass")
    except SyntaxError:
        return None
    args = tree.body[0].args
    positional = args.posonlyargs + args.args
    out = {}
    for arg, default in zip(positional[len(positional) - len(args.defaults):], args.defaults):
        out[arg.arg] = default
    for arg, default in zip(args.kwonlyargs, args.kw_defaults):
        if default is not None:
            out[arg.arg] = default
    return {k: _value(v) for k, v in out.items()}


def _value(node):
    """A default as a value: a literal, or an expression of math's functions ("radians(30)")."""
    try:
        return ast.literal_eval(node)
    except ValueError:
        text = ast.unparse(node)
        try:
            return eval(compile(ast.Expression(node), "<default>", "eval"), {"__builtins__": {}}, vars(math))
        except Exception:  # noqa: BLE001 - a name the docs use for an object ("Gimbal()"): compared as text
            return text


def _documented_and_real(name, obj):
    """(documented defaults, real defaults) of a public callable, or None when its docstring spells
    out no signature."""
    doc = (obj.__doc__ or "").strip().splitlines()
    target = obj.__init__ if inspect.isclass(obj) else obj
    try:  # a Python function or class
        real = {k: p.default for k, p in inspect.signature(target).parameters.items()
                if p.default is not inspect.Parameter.empty}
        hand = doc[0] if doc else ""
    except (ValueError, TypeError):  # compiled: pybind11 puts the real signature first
        lines = [l for l in (target.__doc__ or "").splitlines() if l.strip()]
        real = _defaults(lines[0]) if lines else None
        hand = next((l for l in (lines[1:] if not inspect.isclass(obj) else doc)
                     if re.match(rf"\s*{re.escape(name)}\(", l)), "")
    documented = _defaults(hand) if hand.strip().startswith(f"{name}(") else None
    if documented is None or real is None:
        return None
    return documented, real


CALLABLES = [(n, getattr(sightline, n)) for n in sightline.__all__ if callable(getattr(sightline, n, None))]
CHECKED = [(n, o) for n, o in CALLABLES if _documented_and_real(n, o) is not None]


def test_the_signatures_are_found():
    names = {n for n, _ in CHECKED}
    assert {"harris", "track", "select_features", "Tracker", "simulate", "replay", "Pipeline"} <= names, names


@pytest.mark.parametrize("name,obj", CHECKED, ids=[n for n, _ in CHECKED])
def test_documented_defaults_are_the_real_ones(name, obj):
    documented, real = _documented_and_real(name, obj)
    for keyword, value in documented.items():
        assert keyword in real, f"{name}: the docstring gives {keyword}={value!r}, which is no keyword of the call"
        expected = real[keyword]
        if isinstance(expected, float) or isinstance(value, float):
            assert value == pytest.approx(expected, rel=1e-12, abs=0), (name, keyword, value, expected)
        else:
            assert value == expected, (name, keyword, value, expected)
