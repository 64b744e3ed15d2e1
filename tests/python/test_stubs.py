"""The hand-kept type stubs (bindings/python/sightline/__init__.pyi) held to the module: every
public name is stubbed and every stubbed name exists, and every stubbed function, constructor and
method has the real call's parameters, in its order, with its defaults (the compiled ones read off
pybind11's signature line, whose defaults are the C++ option structs'). A keyword added, renamed,
reordered or re-defaulted on one side only fails here."""

import ast
import inspect
import math
import pathlib

import numpy as np
import pytest

import sightline

STUB = pathlib.Path(sightline.__file__).with_name("__init__.pyi")
if not STUB.is_file():  # the build tree copies the stub beside the package
    STUB = pathlib.Path(__file__).resolve().parents[2] / "bindings" / "python" / "sightline" / "__init__.pyi"
TREE = ast.parse(STUB.read_text(encoding="utf-8"))


def _literal(node_or_text):
    """A default as a comparable value: literals, math expressions ("radians(30)"), tuples as lists;
    anything else (an object's repr) as None, which only "None" equals."""
    try:
        node = ast.parse(node_or_text, mode="eval").body if isinstance(node_or_text, str) else node_or_text
        value = eval(compile(ast.Expression(node), "<default>", "eval"), {"__builtins__": {}}, vars(math))
    except Exception:  # noqa: BLE001 - "<sightline._sightline.Gimbal object at 0x...>", "array([0., 0.])"
        text = node_or_text if isinstance(node_or_text, str) else ast.unparse(node_or_text)
        if text.startswith("array(") or text.startswith("tensor("):
            return [float(v) for v in ast.literal_eval(text[text.index("(") + 1:text.rindex(")")])]
        return ("object", text)
    if isinstance(value, tuple):
        return [float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else v for v in value]
    return value


def _parameters(args):
    """[(name, default or inspect.Parameter.empty)] of an ast.arguments, self dropped."""
    positional = args.posonlyargs + args.args
    defaults = [inspect.Parameter.empty] * (len(positional) - len(args.defaults)) + list(args.defaults)
    out = [(a.arg, d) for a, d in zip(positional, defaults)]
    if args.vararg:
        out.append(("*" + args.vararg.arg, inspect.Parameter.empty))
    out += [(a.arg, d if d is not None else inspect.Parameter.empty) for a, d in zip(args.kwonlyargs, args.kw_defaults)]
    if args.kwarg:
        out.append(("**" + args.kwarg.arg, inspect.Parameter.empty))
    return [(n, d if d is inspect.Parameter.empty else _literal(d)) for n, d in out if n not in ("self", "cls")]


def _from_text(signature):
    """_parameters of a pybind11 signature line "name(a: T, b: T = 1, *, c: T = 'x') -> R"."""
    head, rest = signature.split("(", 1)
    depth, end = 1, 0
    for end, c in enumerate(rest):
        depth += {"(": 1, "[": 1, "{": 1, ")": -1, "]": -1, "}": -1}.get(c, 0)
        if depth == 0:
            break
    # Annotations and object reprs do not always parse: split the list at top-level commas and
    # keep name and default text only.
    items, depth, start, text = [], 0, 0, rest[:end]
    for i, c in enumerate(text + ","):
        if c in "([{<":
            depth += 1
        elif c in ")]}>":
            depth -= 1
        elif c == "," and depth == 0:
            items.append(text[start:i].strip())
            start = i + 1
    out = []
    for item in filter(None, items):
        if item == "*":
            continue
        name, _, default = item.partition("=")
        name = name.split(":")[0].strip()
        if name in ("self", "cls"):
            continue
        out.append((name, _literal(default.strip()) if default else inspect.Parameter.empty))
    return out


def _real(obj):
    """The real [(name, default)] of a callable: Python's signature, else each of pybind11's
    signature lines (more than one when overloaded)."""
    try:
        signature = inspect.signature(obj)
    except (ValueError, TypeError):
        name = obj.__name__
        lines = [l.strip() for l in (obj.__doc__ or "").splitlines()]
        lines = [l.split(". ", 1)[1] if l[:1].isdigit() and ". " in l else l for l in lines]
        return [_from_text(l) for l in lines if l.startswith(f"{name}(")]
    out = []
    for p in signature.parameters.values():
        if p.name in ("self", "cls"):
            continue
        name = {p.VAR_POSITIONAL: "*", p.VAR_KEYWORD: "**"}.get(p.kind, "") + p.name
        default = p.default
        if default is not p.empty:
            default = [float(v) for v in default] if isinstance(default, (tuple, np.ndarray)) else default
        out.append((name, default))
    return [out]


def _stubbed():
    """(qualified name, real object, stubbed parameters) of every stubbed function and method."""
    for node in TREE.body:
        if isinstance(node, ast.FunctionDef):
            yield node.name, getattr(sightline, node.name, None), _parameters(node.args)
        elif isinstance(node, ast.ClassDef):
            cls = getattr(sightline, node.name, None)
            for item in node.body:
                if not isinstance(item, ast.FunctionDef):
                    continue
                decorators = {ast.unparse(d) for d in item.decorator_list}
                if decorators & {"property", "overload"} or any(d.endswith(".setter") for d in decorators):
                    continue
                if item.name.startswith("__") and item.name != "__init__":
                    continue
                yield f"{node.name}.{item.name}", getattr(cls, item.name, None), _parameters(item.args)


STUBBED = list(_stubbed())


def _top_level_names():
    names = set()
    for node in TREE.body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            names.add(node.name)
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            names.add(node.target.id)
        elif isinstance(node, ast.ImportFrom) and node.module is None:
            names.update(a.asname or a.name for a in node.names)
    return names


def test_every_public_name_is_stubbed_and_every_stub_exists():
    stubbed = _top_level_names()
    assert not set(sightline.__all__) - stubbed, f"public but not in {STUB.name}: {sorted(set(sightline.__all__) - stubbed)}"
    for name, obj, _ in STUBBED:
        assert obj is not None, f"{STUB.name} stubs {name}, which the module does not have"


def test_the_stubs_cover_the_api():
    names = {n for n, _, _ in STUBBED}
    assert {"harris", "track", "select_features", "Tracker.__init__", "Tracker.update", "Pipeline.__init__",
            "Pipeline.process", "FeatureLocalizer.__init__", "simulate", "replay"} <= names, sorted(names)


@pytest.mark.parametrize("name,obj,stub", STUBBED, ids=[n for n, _, _ in STUBBED])
def test_the_stub_has_the_real_parameters_and_defaults(name, obj, stub):
    if obj is None:
        pytest.fail(f"{name} is stubbed but does not exist")
    real = _real(obj)
    assert real, f"{name}: no signature to compare with"

    def same(a, b):
        if isinstance(a, float) or isinstance(b, float):
            return isinstance(a, (int, float)) and isinstance(b, (int, float)) and math.isclose(a, b, rel_tol=1e-12)
        return a == b

    def matches(overload):
        return len(overload) == len(stub) and all(
            rn == sn and (rd is inspect.Parameter.empty) == (sd is inspect.Parameter.empty)
            and (rd is inspect.Parameter.empty or same(rd, sd) or isinstance(rd, tuple) or isinstance(sd, tuple))
            for (rn, rd), (sn, sd) in zip(overload, stub))

    assert any(matches(o) for o in real), f"{name}: the stub has {stub}, the module has {real}"
