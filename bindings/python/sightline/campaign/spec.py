"""The campaign file: its located YAML, the variables and their expressions, and the runs it describes."""

import ast
import hashlib
import io
import json
import math
import os
import pathlib

import numpy as np

from .. import _sightline
from ..simulate import scenario as _scenario

CampaignError = _sightline.Error


class _Located:
    """A YAML document as plain values, with the line of every mapping key by its key path."""

    def __init__(self, text, source):
        import yaml

        self.source, self.lines = source, {}
        try:
            node = yaml.compose(text, Loader=yaml.SafeLoader)
        except yaml.YAMLError as e:
            mark = getattr(e, "problem_mark", None)
            line = f":{mark.line + 1}" if mark is not None else ""
            raise CampaignError(f"{source}{line}: not valid YAML: {getattr(e, 'problem', None) or e}") from None
        self.value = {} if node is None else self._build(node, "")

    def _build(self, node, path):
        import yaml

        if isinstance(node, yaml.MappingNode):
            out = {}
            for key_node, value_node in node.value:
                key = self._build(key_node, path)
                if not isinstance(key, (str, int, float, bool)):
                    raise CampaignError(f"{self.source}:{key_node.start_mark.line + 1}: {path or '<top>'}: keys must be plain")
                child = f"{path}.{key}" if path else str(key)
                if key in out:
                    raise CampaignError(f"{self.source}:{key_node.start_mark.line + 1}: {child}: repeated key")
                self.lines[child] = key_node.start_mark.line + 1
                out[key] = self._build(value_node, child)
            return out
        if isinstance(node, yaml.SequenceNode):
            return [self._build(v, f"{path}[{i}]") for i, v in enumerate(node.value)]
        return yaml.SafeLoader(io.StringIO("")).construct_object(node, deep=True)

    def where(self, path):
        """'file:line: path' for an error about the key at path (or its nearest located parent)."""
        probe = path
        while probe and probe not in self.lines:
            probe = probe.rsplit(".", 1)[0] if "." in probe else ""
        line = f":{self.lines[probe]}" if probe else ""
        return f"{self.source}{line}: {path}"


_FUNCTIONS = {
    "sin": math.sin, "cos": math.cos, "tan": math.tan, "radians": math.radians, "degrees": math.degrees,
    "sqrt": math.sqrt, "hypot": math.hypot, "atan2": math.atan2, "abs": abs, "min": min, "max": max,
    "round": round,
}
_OPERATORS = {
    ast.Add: lambda a, b: a + b, ast.Sub: lambda a, b: a - b, ast.Mult: lambda a, b: a * b,
    ast.Div: lambda a, b: a / b, ast.Pow: lambda a, b: a ** b, ast.Mod: lambda a, b: a % b,
}


class _Expression:
    """``=expr``: arithmetic over the sampled variables (no names, calls or syntax beyond the listed)."""

    def __init__(self, text, variables, where):
        self.text, self.where = text, where
        try:
            self.tree = ast.parse(text, mode="eval").body
        except SyntaxError as e:
            raise CampaignError(f"{where}: expression {text!r} is not valid: {e.msg}") from None
        self._check(self.tree, variables)

    def _check(self, node, variables):
        if isinstance(node, ast.Constant) and isinstance(node.value, (int, float, str)) and not isinstance(node.value, bool):
            return
        if isinstance(node, ast.Name):
            if node.id not in variables:
                known = ", ".join(variables) or "none"
                raise CampaignError(f"{self.where}: expression {self.text!r} names {node.id!r}, which is not a variable (variables: {known})")
            return
        if isinstance(node, ast.BinOp) and type(node.op) in _OPERATORS:
            self._check(node.left, variables)
            self._check(node.right, variables)
            return
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.USub, ast.UAdd)):
            self._check(node.operand, variables)
            return
        if isinstance(node, ast.List):
            for e in node.elts:
                self._check(e, variables)
            return
        if (isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id in _FUNCTIONS
                and not node.keywords):
            for a in node.args:
                self._check(a, variables)
            return
        raise CampaignError(f"{self.where}: expression {self.text!r}: {ast.unparse(node)!r} is not allowed "
                            f"(numbers, variables, + - * / ** %, lists and {', '.join(_FUNCTIONS)})")

    def evaluate(self, values):
        def ev(node):
            if isinstance(node, ast.Constant):
                return node.value
            if isinstance(node, ast.Name):
                return values[node.id]
            if isinstance(node, ast.BinOp):
                return _OPERATORS[type(node.op)](ev(node.left), ev(node.right))
            if isinstance(node, ast.UnaryOp):
                return -ev(node.operand) if isinstance(node.op, ast.USub) else ev(node.operand)
            if isinstance(node, ast.List):
                return [ev(e) for e in node.elts]
            return _FUNCTIONS[node.func.id](*[ev(a) for a in node.args])

        try:
            result = ev(self.tree)
        except (ArithmeticError, TypeError, ValueError) as e:
            raise CampaignError(f"{self.where}: expression {self.text!r} fails: {e}") from None
        return result


def _compile_value(value, variables, where):
    """A set value with every '=expr' string compiled (inside lists and maps too)."""
    if isinstance(value, str) and value.startswith("="):
        return _Expression(value[1:], variables, where)
    if isinstance(value, list):
        return [_compile_value(v, variables, f"{where}[{i}]") for i, v in enumerate(value)]
    if isinstance(value, dict):
        return {k: _compile_value(v, variables, f"{where}.{k}") for k, v in value.items()}
    return value


def _evaluate_value(value, values):
    if isinstance(value, _Expression):
        result = value.evaluate(values)
        if isinstance(result, float) and not math.isfinite(result):
            raise CampaignError(f"{value.where}: expression {value.text!r} gives {result}")
        return result
    if isinstance(value, list):
        return [_evaluate_value(v, values) for v in value]
    if isinstance(value, dict):
        return {k: _evaluate_value(v, values) for k, v in value.items()}
    return value


def _number(value, where, what):
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise CampaignError(f"{where}: {what} must be a finite number, got {value!r}")
    return float(value)


class _Variable:
    """One random variable: its distribution, clipping and rounding."""

    KEYS = {"uniform", "normal", "choice", "weights", "min", "max", "integer"}

    def __init__(self, name, spec, doc, where):
        self.name = name
        if not isinstance(spec, dict):
            raise CampaignError(f"{where}: a variable is a map such as {{uniform: [0, 1]}}, got {spec!r}")
        unknown = sorted(set(spec) - self.KEYS)
        if unknown:
            raise CampaignError(f"{doc.where(f'variables.{name}.{unknown[0]}')}: unknown key (known: {', '.join(sorted(self.KEYS))})")
        kinds = [k for k in ("uniform", "normal", "choice") if k in spec]
        if len(kinds) != 1:
            raise CampaignError(f"{where}: give exactly one of uniform, normal or choice")
        self.kind = kinds[0]
        at = doc.where(f"variables.{name}.{self.kind}")
        body = spec[self.kind]
        if self.kind == "uniform":
            if not isinstance(body, list) or len(body) != 2:
                raise CampaignError(f"{at}: uniform takes [low, high], got {body!r}")
            self.low, self.high = (_number(v, at, "each bound") for v in body)
            if not self.low < self.high:
                raise CampaignError(f"{at}: low must be below high, got [{body[0]}, {body[1]}]")
        elif self.kind == "normal":
            if not isinstance(body, dict) or set(body) != {"mean", "sd"}:
                raise CampaignError(f"{at}: normal takes {{mean: m, sd: s}}, got {body!r}")
            self.mean = _number(body["mean"], at, "mean")
            self.sd = _number(body["sd"], at, "sd")
            if self.sd <= 0:
                raise CampaignError(f"{at}: sd must be positive, got {body['sd']}")
        else:
            if not isinstance(body, list) or not body:
                raise CampaignError(f"{at}: choice takes a non-empty list of values, got {body!r}")
            if len({json.dumps(v, sort_keys=True) for v in body}) != len(body):
                raise CampaignError(f"{at}: the choices must differ, got {body!r}")
            self.choices = body
            self.weights = None
            if "weights" in spec:
                w = spec["weights"]
                wat = doc.where(f"variables.{name}.weights")
                if not isinstance(w, list) or len(w) != len(body):
                    raise CampaignError(f"{wat}: one weight per choice ({len(body)}), got {w!r}")
                w = [_number(v, wat, "each weight") for v in w]
                if min(w) < 0 or sum(w) <= 0:
                    raise CampaignError(f"{wat}: weights must be non-negative with a positive sum, got {spec['weights']!r}")
                self.weights = np.asarray(w) / sum(w)
        if self.kind == "choice" and any(k in spec for k in ("min", "max", "integer")):
            raise CampaignError(f"{where}: min, max and integer apply to numbers, not to a choice")
        if self.kind != "choice" and "weights" in spec:
            raise CampaignError(f"{doc.where(f'variables.{name}.weights')}: weights apply to a choice only")
        self.min = _number(spec["min"], doc.where(f"variables.{name}.min"), "min") if "min" in spec else -math.inf
        self.max = _number(spec["max"], doc.where(f"variables.{name}.max"), "max") if "max" in spec else math.inf
        if self.min > self.max:
            raise CampaignError(f"{where}: min must not exceed max, got {self.min} > {self.max}")
        self.integer = spec.get("integer", False)
        if not isinstance(self.integer, bool):
            raise CampaignError(f"{doc.where(f'variables.{name}.integer')}: must be true or false, got {self.integer!r}")

    def sample(self, rng):
        if self.kind == "choice":
            return self.choices[int(rng.choice(len(self.choices), p=self.weights))]
        value = rng.uniform(self.low, self.high) if self.kind == "uniform" else rng.normal(self.mean, self.sd)
        value = min(max(float(value), self.min), self.max)
        return int(round(value)) if self.integer else value


class RunSpec:
    """One run of a campaign: its index, scenario seed, sampled values and the overrides they make."""

    def __init__(self, index, seed, values, overrides):
        self.index, self.seed, self.values, self.overrides = index, seed, values, overrides

    def __repr__(self):
        return f"RunSpec(index={self.index}, seed={self.seed}, values={self.values})"


class Campaign:
    """A loaded, checked campaign file (see the module's docstring); ``load_campaign`` makes one."""

    KEYS = {"name", "base", "runs", "seed", "variables", "set", "cases"}

    def __init__(self, text, source="<string>", base_dir=""):
        doc = _Located(text, source)
        self.source = source
        top = doc.value
        if not isinstance(top, dict):
            raise CampaignError(f"{source}: a campaign file is a YAML mapping, got {type(top).__name__}")
        unknown = sorted(set(top) - self.KEYS)
        if unknown:
            raise CampaignError(f"{doc.where(unknown[0])}: unknown key (known: {', '.join(sorted(self.KEYS))})")
        self.name = top.get("name", pathlib.Path(source).stem if source != "<string>" else "campaign")
        if not isinstance(self.name, str) or not self.name or "/" in self.name or "\\" in self.name:
            raise CampaignError(f"{doc.where('name')}: must be a non-empty name without / or \\, got {self.name!r}")
        base = top.get("base")
        if base is None:
            self.base, self.base_text = None, ""
        else:
            if not isinstance(base, str) or not base:
                raise CampaignError(f"{doc.where('base')}: must be a scenario file name, got {base!r}")
            path = pathlib.Path(base_dir or ".") / base
            if not path.is_file():
                raise CampaignError(f"{doc.where('base')}: scenario file {str(path)!r} does not exist")
            self.base, self.base_text = str(path.resolve()), path.read_text(encoding="utf-8")
        self.runs = top.get("runs", 100)
        if isinstance(self.runs, bool) or not isinstance(self.runs, int) or not 1 <= self.runs <= 1_000_000:
            raise CampaignError(f"{doc.where('runs')}: must be an integer in [1, 1000000], got {self.runs!r}")
        self.seed = top.get("seed", 1)
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or not 0 <= self.seed < 2**63:
            raise CampaignError(f"{doc.where('seed')}: must be an integer in [0, 2^63), got {self.seed!r}")

        variables = top.get("variables", {})
        if not isinstance(variables, dict):
            raise CampaignError(f"{doc.where('variables')}: must be a map of name: distribution")
        self.variables = []
        for name, spec in variables.items():
            if not isinstance(name, str) or not name.isidentifier() or name in _FUNCTIONS:
                raise CampaignError(f"{doc.where(f'variables.{name}')}: a variable name is an identifier "
                                    f"(letters, digits, _) and not a function name, got {name!r}")
            self.variables.append(_Variable(name, spec, doc, doc.where(f"variables.{name}")))
        names = [v.name for v in self.variables]

        self.sets = []  # (key path, compiled value, where, case) in application order
        fixed = top.get("set", {})
        if not isinstance(fixed, dict):
            raise CampaignError(f"{doc.where('set')}: must be a map of scenario key path: value")
        for key, value in fixed.items():
            where = doc.where(f"set.{key}")
            self.sets.append((self._key(key, where), _compile_value(value, names, where), where, None))
        cases = top.get("cases", {})
        if not isinstance(cases, dict):
            raise CampaignError(f"{doc.where('cases')}: must be a map of choice variable: {{value: {{key: value}}}}")
        by_name = {v.name: v for v in self.variables}
        for name, table in cases.items():
            where = doc.where(f"cases.{name}")
            variable = by_name.get(name)
            if variable is None or variable.kind != "choice":
                raise CampaignError(f"{where}: cases belong to a choice variable, and {name!r} is not one")
            if not isinstance(table, dict):
                raise CampaignError(f"{where}: must be a map of choice: {{key path: value}}")
            for choice, entries in table.items():
                cwhere = doc.where(f"cases.{name}.{choice}")
                if choice not in variable.choices:
                    raise CampaignError(f"{cwhere}: {choice!r} is not one of {name}'s choices {variable.choices}")
                if not isinstance(entries, dict):
                    raise CampaignError(f"{cwhere}: must be a map of scenario key path: value")
                for key, value in entries.items():
                    kwhere = doc.where(f"cases.{name}.{choice}.{key}")
                    self.sets.append((self._key(key, kwhere), _compile_value(value, names, kwhere), kwhere, (name, choice)))
        self._fingerprint = hashlib.sha256(
            json.dumps([self.base_text, self.seed, text], sort_keys=True).encode()).hexdigest()
        self._checked = {}

    @staticmethod
    def _key(key, where):
        if not isinstance(key, str) or not key or any(c in key for c in "= \t\n"):
            raise CampaignError(f"{where}: a scenario key path such as vehicle.airspeed or obstacles[0].north, got {key!r}")
        return key

    def run(self, index):
        """The RunSpec of run ``index`` (0-based): a function of (seed, index) alone."""
        if not 0 <= index < 2**31:
            raise CampaignError(f"run index must be in [0, 2^31), got {index}")
        sequence = np.random.SeedSequence([self.seed, index])
        rng = np.random.Generator(np.random.PCG64(sequence))
        seed = int(sequence.generate_state(1, np.uint64)[0]) >> 1  # the scenario's seed, in [0, 2^63)
        values = {v.name: v.sample(rng) for v in self.variables}
        overrides = [f"seed={seed}"]
        for key, value, where, case in self.sets:
            if case is not None and values[case[0]] != case[1]:
                continue
            overrides.append(f"{key}={json.dumps(_evaluate_value(value, values))}")
        return RunSpec(index, seed, values, overrides)

    def check(self, index):
        """Raises CampaignError (file, run, key) when run ``index``'s scenario would be refused."""
        spec = self.run(index)
        try:
            _scenario(self.base, overrides=spec.overrides)
        except _sightline.Error as e:
            message = str(e)
            where = self.source
            for key, _, kwhere, case in self.sets:
                if (case is None or spec.values[case[0]] == case[1]) and key in message:
                    where = kwhere
            raise CampaignError(f"{where}: run {index} (values {json.dumps(spec.values)}): {message}") from None
        return spec

    def fingerprint(self, spec):
        """What identifies a run's result: the campaign text, the base scenario and its overrides."""
        return hashlib.sha256(json.dumps([self._fingerprint, spec.index, spec.overrides]).encode()).hexdigest()[:20]


def load_campaign(path_or_text):
    """A Campaign from a file path (str or PathLike) or YAML text; errors name file, line and key."""
    if isinstance(path_or_text, os.PathLike) or (
            isinstance(path_or_text, str) and "\n" not in path_or_text and path_or_text.strip().endswith((".yaml", ".yml"))):
        path = pathlib.Path(path_or_text)
        if not path.is_file():
            raise CampaignError(f"campaign: file {str(path)!r} does not exist")
        return Campaign(path.read_text(encoding="utf-8"), str(path), str(path.parent))
    if isinstance(path_or_text, str):
        return Campaign(path_or_text)
    raise TypeError(f"campaign must be a path or YAML text, got {type(path_or_text).__name__}")


