"""``sightline.campaign``: Monte-Carlo campaigns of closed-loop flights, distributed with Dask.

A campaign file (YAML) names a base scenario, the random variables of the encounter and how they set
scenario keys; every run is ``sightline.simulate`` on one sampled scenario with its own seed::

    name: encounters
    base: paper_short.yaml          # a scenario file, relative to this file (omit: the built-in one)
    runs: 500
    seed: 2026                      # master seed: run i depends only on (seed, i)
    variables:                      # sampled in this order, each run
      kind: {choice: [box, cylinder]}
      offset_m: {uniform: [-40, 40]}
      airspeed: {normal: {mean: 13, sd: 2}, min: 9, max: 18}
      targets: {uniform: [100, 200], integer: true}
    set:                            # scenario key path: value, applied to every run in this order;
      vehicle.airspeed: =airspeed   # a string starting with '=' is an expression of the variables
      obstacles[0].north: =offset_m
    cases:                          # per value of a choice variable: more key paths to set
      kind:
        cylinder: {obstacles[0].shape: cylinder, obstacles[0].radius: 20,
                   obstacles[0].size_north: null, obstacles[0].size_east: null}

Distributions: ``uniform: [low, high]``, ``normal: {mean, sd}``, ``choice: [values]`` (with optional
``weights: [...]``); ``min``/``max`` clip a number, ``integer: true`` rounds it. Expressions use
numbers, the variables, ``+ - * / ** %``, parentheses, lists, and ``sin cos tan radians degrees sqrt
hypot atan2 abs min max round``. Key paths are the CLI's ``--set`` paths. A bad file is an error naming
the file, the line and the key path, before any run starts; so is a sampled scenario the simulator
would refuse (every run's scenario is checked first).

``campaign(path, out_dir, ...)`` runs it on a Dask ``LocalCluster`` (this machine's cores) or on the
cluster at ``scheduler``. Results go to ``out_dir``:

- ``runs.jsonl``: the journal, one line appended (and flushed to disk) per finished run; a rerun of
  the same command reads it and skips what is done, so an interrupted campaign loses nothing;
- ``runs.csv``: one row per run, sorted by run, rewritten atomically as runs finish: its seed, the
  sampled values, every summary figure, status (``ok``, ``collision`` or ``error``) and the error;
  a function of the campaign file alone (no wall-clock figures), so a rerun gives the same rows;
- ``campaign.json``: the totals (collisions, clearance and error percentiles, runs per minute, the
  engine and its workers), written at the end;
- ``figures/``: success against each variable, the clearance distribution, the cylinder error
  against the range of first sight, every flown path overhead (``campaign_figures``);
- ``runs/NNNN/``: each run's own folder, only with ``keep_runs``.
"""

import ast
import csv
import hashlib
import io
import json
import math
import os
import pathlib
import sys
import tempfile
import time

import numpy as np

from . import _sightline
from ._atomic import save_figure_atomically, write_atomically
from .simulate import scenario as _scenario
from .simulate import simulate as _simulate

__all__ = ["Campaign", "CampaignError", "RunSpec", "load_campaign", "campaign", "campaign_figures", "fly_run", "report"]

CampaignError = _sightline.Error


# ---------------------------------------------------------------------------------------------------
# The campaign file
# ---------------------------------------------------------------------------------------------------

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


# ---------------------------------------------------------------------------------------------------
# One run (on a worker)
# ---------------------------------------------------------------------------------------------------

def _read_rows(path):
    if not path.exists():
        return []
    with open(path, newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))


def _float(cell):
    try:
        return float(cell) if cell not in (None, "") else math.nan
    except ValueError:
        return math.nan


def _figures_of_run(summary, run_dir):
    """Every summary figure as flat columns, plus what the campaign derives from the run's files."""
    f = summary.get("features") or {}
    rejections = summary.get("rejections") or {}
    avoidances = summary.get("avoidance") or []
    safety_margin = summary["scenario"]["avoidance"]["safety_margin"]
    row = {
        "collided": bool(summary["collided"]),
        "reached_final_waypoint": bool(summary["reached_final_waypoint"]),
        "min_clearance_m": summary.get("min_clearance_m"),
        "safety_margin_m": safety_margin,
        "frames": summary["frames"],
        "duration_s": summary["duration_s"],
        "localized": f.get("localized"),
        "outlier_fraction": f.get("outlier_fraction"),
        "median_error_m": f.get("median_error_m"),
        "avoidances": len(avoidances),
        "avoidance_began_s": avoidances[0]["began_s"] if avoidances else None,
        "avoidance_direction": avoidances[0]["direction"] if avoidances else "",
        "orbit_radius_m": avoidances[0]["orbit_radius_m"] if avoidances else None,
        "cannot_avoid": any(a.get("cannot_avoid", False) for a in avoidances),
    }
    c, t = summary.get("cylinder"), summary.get("cylinder_truth")
    row["cylinder_centre_error_m"] = math.hypot(c["center_n"] - t["center_n"], c["center_e"] - t["center_e"]) if c and t else None
    row["cylinder_radius_error_m"] = c["radius"] - t["radius"] if c and t else None
    for name in ("ambiguous", "forward_backward", "epipolar", "reprojection", "low_score", "other_lost"):
        row[f"rejected_{name}"] = rejections.get(name)

    trajectory = _read_rows(run_dir / "trajectory.csv")
    clearance_by_frame = {int(r["frame"]): _float(r["clearance"]) for r in trajectory}
    first = next(iter(_read_rows(run_dir / "cylinders.csv")), None)
    row["first_sight_s"] = _float(first["time"]) if first else None
    sight_range = clearance_by_frame.get(int(first["frame"]), math.nan) if first else math.nan
    row["first_sight_range_m"] = sight_range if math.isfinite(sight_range) else None
    rate = summary["scenario"]["camera"]["frame_rate"]
    step = max(1, int(round(rate / 2)))  # the path at 2 points a second
    picked = trajectory[::step] + ([trajectory[-1]] if trajectory and (len(trajectory) - 1) % step else [])
    path = [[round(_float(r["north"]), 2), round(_float(r["east"]), 2)] for r in picked]
    obstacles = _read_rows(run_dir / "obstacles.csv")
    return row, path, obstacles


def _status(row):
    return "collision" if row.get("collided") else "ok"


def fly_run(base, spec, run_dir=None):
    """Flies one RunSpec (on a Dask worker or here) and returns its journal record: never raises for
    a run that fails, which is recorded with its error."""
    started = time.perf_counter()
    record = {"run": spec.index, "seed": spec.seed, "values": spec.values}
    try:
        with tempfile.TemporaryDirectory(prefix="sightline-run-") as tmp:
            out = pathlib.Path(run_dir) if run_dir else pathlib.Path(tmp)
            summary = _simulate(base, out, threads=1, video=False, overrides=spec.overrides)
            row, path, obstacles = _figures_of_run(summary, out)
        record.update(figures=row, status=_status(row), error="", path=path, obstacles=obstacles)
    except Exception as e:  # noqa: BLE001 - a failed run is a result of the campaign, not its end
        record.update(figures={}, status="error", error=f"{type(e).__name__}: {e}", path=[], obstacles=[])
    record["wall_s"] = time.perf_counter() - started
    return record


# ---------------------------------------------------------------------------------------------------
# Results
# ---------------------------------------------------------------------------------------------------

def _cell(value):
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value) if math.isfinite(value) else ""
    if isinstance(value, (list, dict)):
        return json.dumps(value)
    return str(value)


_FIGURE_COLUMNS = [
    "collided", "reached_final_waypoint", "min_clearance_m", "safety_margin_m", "frames", "duration_s",
    "localized", "outlier_fraction", "median_error_m", "avoidances", "avoidance_began_s", "avoidance_direction",
    "orbit_radius_m", "cannot_avoid", "cylinder_centre_error_m", "cylinder_radius_error_m", "first_sight_s",
    "first_sight_range_m", "rejected_ambiguous", "rejected_forward_backward", "rejected_epipolar",
    "rejected_reprojection", "rejected_low_score", "rejected_other_lost",
]


def runs_csv_text(records, variable_names):
    """runs.csv of journal records: one row per run, sorted by run."""
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(["run", "seed", *variable_names, "status", *_FIGURE_COLUMNS, "error"])
    for r in sorted(records, key=lambda r: r["run"]):
        fig = r.get("figures") or {}
        writer.writerow([r["run"], r["seed"], *[_cell(r["values"].get(n)) for n in variable_names], r["status"],
                         *[_cell(fig.get(c)) for c in _FIGURE_COLUMNS], r.get("error", "")])
    return out.getvalue()


class _Journal:
    """runs.jsonl: one JSON line per finished run, appended and synced; a torn last line (a crash
    while writing) is ignored on reading."""

    def __init__(self, path):
        self.path = pathlib.Path(path)
        self.records = {}
        if self.path.exists():
            with open(self.path, encoding="utf-8") as f:
                for line in f:
                    try:
                        record = json.loads(line)
                    except json.JSONDecodeError:
                        continue  # the torn tail of an interrupted append
                    self.records.setdefault(record["run"], record)
        self._file = None

    def append(self, record):
        if record["run"] in self.records:
            return False  # a run retried after its worker died and finished twice: counted once
        if self._file is None:
            self._file = open(self.path, "a", encoding="utf-8")
            if self._file.tell() > 0:  # a torn tail must not swallow the next record
                with open(self.path, "rb") as f:
                    f.seek(-1, os.SEEK_END)
                    if f.read(1) != b"\n":
                        self._file.write("\n")
        self._file.write(json.dumps(record, separators=(",", ":")) + "\n")
        self._file.flush()
        os.fsync(self._file.fileno())
        self.records[record["run"]] = record
        return True

    def close(self):
        if self._file is not None:
            self._file.close()
            self._file = None


def _percentiles(values, ps):
    values = np.asarray([v for v in values if v is not None and math.isfinite(v)], dtype=float)
    if values.size == 0:
        return {f"p{p}": None for p in ps}
    return {f"p{p}": float(np.percentile(values, p)) for p in ps}


def totals(records, elapsed_s, engine, workers, ran):
    """campaign.json's figures from the journal records."""
    done = list(records)
    ok = [r for r in done if r["status"] != "error"]
    figs = [r["figures"] for r in ok]
    # Clearance is to built obstacles' footprints: a terrain-only encounter has none (its collision
    # with the ground still counts), so the share of clear runs is over the runs that have one.
    clearance = [f["min_clearance_m"] for f in figs]
    half_margin = [f["min_clearance_m"] >= f["safety_margin_m"] / 2 for f in figs if f["min_clearance_m"] is not None]
    return {
        "runs": len(done),
        "completed": len(ok),
        "errors": len(done) - len(ok),
        "collisions": sum(bool(f["collided"]) for f in figs),
        "reached_final_waypoint": sum(bool(f["reached_final_waypoint"]) for f in figs),
        "avoided": sum(f["avoidances"] > 0 for f in figs),
        "cannot_avoid": sum(bool(f["cannot_avoid"]) for f in figs),
        "clearance_m": _percentiles(clearance, (1, 5, 50)),
        "runs_with_clearance": len(half_margin),
        "clearance_at_least_half_margin": (sum(half_margin) / len(half_margin)) if half_margin else None,
        "outlier_fraction": _percentiles([f["outlier_fraction"] for f in figs], (50, 95)),
        "cylinder_centre_error_m": _percentiles([f["cylinder_centre_error_m"] for f in figs], (50, 95)),
        "cylinder_radius_error_m": _percentiles([f["cylinder_radius_error_m"] for f in figs], (5, 50, 95)),
        "this_session": {"runs": ran, "elapsed_s": elapsed_s,
                         "runs_per_minute": ran / elapsed_s * 60 if elapsed_s > 0 and ran else None,
                         "mean_run_s": float(np.mean([r["wall_s"] for r in done])) if done else None},
        "run_seconds_total": float(sum(r["wall_s"] for r in done)),  # every run's own wall time, all sessions
        "engine": engine,
        "workers": workers,
        "version": _sightline.__version__,
    }


# ---------------------------------------------------------------------------------------------------
# The campaign
# ---------------------------------------------------------------------------------------------------

def _ensure_workers_import_sightline():
    """LocalCluster's worker processes import this package from the same place we did."""
    here = str(pathlib.Path(__file__).resolve().parent.parent)
    parts = [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p]
    if here not in parts:
        os.environ["PYTHONPATH"] = os.pathsep.join([here, *parts])


def campaign(campaign_file, out_dir=None, *, runs=None, scheduler=None, workers=None, keep_runs=False,
             progress=None, figures=True, quiet=True):
    """campaign(campaign_file, out_dir=None, *, runs=None, scheduler=None, workers=None, keep_runs=False, progress=None, figures=True) -> dict

    Runs the campaign file's runs (the first ``runs`` of them when given) on Dask and returns
    campaign.json as a dict. out_dir defaults to ``campaigns/<name>/``; runs already in its journal
    are skipped (a rerun of an interrupted campaign finishes it). scheduler: the address of a running
    Dask scheduler (its workers must import sightline and read the scenario files); without it a
    LocalCluster of ``workers`` processes (default: this machine's cores) is started and closed.
    progress: True for Dask's progress bar on the terminal, a callable given each journal record as
    it arrives, or None (the default: a bar when stderr is a terminal and quiet is false).
    """
    spec = load_campaign(campaign_file)
    count = spec.runs if runs is None else runs
    if isinstance(count, bool) or not isinstance(count, int) or not 1 <= count <= 1_000_000:
        raise CampaignError(f"campaign: runs must be an integer in [1, 1000000], got {runs!r}")
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or not 1 <= workers <= 1024):
        raise CampaignError(f"campaign: workers must be an integer in [1, 1024], got {workers!r}")
    if scheduler is not None and workers is not None:
        raise CampaignError("campaign: workers is for the LocalCluster; a scheduler's cluster has its own")
    specs = [spec.check(i) for i in range(count)]  # every run's scenario is checked before any runs

    out = pathlib.Path(out_dir) if out_dir is not None else pathlib.Path("campaigns") / spec.name
    out.mkdir(parents=True, exist_ok=True)
    journal = _Journal(out / "runs.jsonl")
    for i, record in journal.records.items():
        if i < count and record.get("fingerprint") != spec.fingerprint(specs[i]):
            raise CampaignError(f"campaign: {out} holds results of another campaign (run {i} differs); "
                                f"give a new --out, or remove {out / 'runs.jsonl'}")
    names = [v.name for v in spec.variables]
    todo = [s for s in specs if s.index not in journal.records]
    if keep_runs:
        (out / "runs").mkdir(exist_ok=True)

    engine, worker_count, started, ran = {}, 0, time.perf_counter(), 0
    try:
        if todo:
            engine, worker_count, ran = _run_on_dask(spec, todo, journal, names, out, scheduler, workers,
                                                     keep_runs, progress, quiet, count)
    finally:
        # Also on Ctrl-C or a lost scheduler: runs.csv then holds every run the journal has.
        journal.close()
        records = [journal.records[i] for i in range(count) if i in journal.records]
        write_atomically(out / "runs.csv", runs_csv_text(records, names))
    elapsed = time.perf_counter() - started
    result = totals(records, elapsed, engine or {"name": "none: every run was already done"}, worker_count, ran)
    result["campaign"], result["out_dir"] = spec.source, str(out)
    write_atomically(out / "campaign.json", json.dumps(result, indent=2) + "\n")
    if figures:
        try:
            result["figures"] = [str(p) for p in campaign_figures(out, records, spec)]
        except ImportError as e:
            result["figures"] = []
            if not quiet:
                print(f"campaign figures: not drawn ({e})", file=sys.stderr)
    return result


def _run_on_dask(spec, todo, journal, names, out, scheduler, workers, keep_runs, progress, quiet, count):
    import logging

    import distributed

    _ensure_workers_import_sightline()
    cluster = None
    if scheduler is None:
        n = workers or os.cpu_count() or 1
        cluster = distributed.LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                                           dashboard_address=":0", silence_logs=logging.ERROR)
        client = distributed.Client(cluster)
        engine = {"name": "dask.distributed LocalCluster", "version": distributed.__version__}
    else:
        client = distributed.Client(scheduler, timeout="30s")
        engine = {"name": "dask.distributed", "scheduler": scheduler, "version": distributed.__version__}
    ran = 0
    try:
        worker_count = len(client.scheduler_info()["workers"])
        futures = []
        for s in todo:
            run_dir = str((out / "runs" / f"{s.index:04d}").resolve()) if keep_runs else None
            futures.append(client.submit(fly_run, spec.base, s, run_dir, key=f"sightline-run-{spec.fingerprint(s)}",
                                         pure=False, retries=2))
        bar = progress is True or (progress is None and not quiet and sys.stderr.isatty())
        if bar:
            import threading

            threading.Thread(target=distributed.progress, args=(futures,), kwargs={"multi": False},
                             daemon=True).start()
        last_csv = 0.0
        for future in distributed.as_completed(futures):
            record = future.result()
            record["fingerprint"] = spec.fingerprint(spec.run(record["run"]))
            if journal.append(record):
                ran += 1
                if callable(progress):
                    progress(record)
                now = time.perf_counter()
                if now - last_csv > 2.0:  # runs.csv follows the journal, at most every 2 s
                    records = [journal.records[i] for i in range(count) if i in journal.records]
                    write_atomically(out / "runs.csv", runs_csv_text(records, names))
                    last_csv = now
            future.release()
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    return engine, worker_count, ran


def report(result):
    """The paragraph the CLI prints about a campaign.json dict."""
    def num(v, digits=1):
        return "n/a" if v is None else f"{v:.{digits}f}"

    c, s = result["clearance_m"], result["this_session"]
    lines = [
        f"{result['runs']} runs ({result['completed']} completed, {result['errors']} failed with an error): "
        f"{result['collisions']} collisions, {result['avoided']} avoidances, {result['cannot_avoid']} flagged "
        f"cannot_avoid, {result['reached_final_waypoint']} reached the final waypoint.",
        f"Clearance p1 {num(c['p1'])} m, p5 {num(c['p5'])} m, median {num(c['p50'])} m; "
        f"at least half the safety margin in {num(100 * result['clearance_at_least_half_margin'] if result['clearance_at_least_half_margin'] is not None else None)}% "
        f"of the {result['runs_with_clearance']} runs with a built obstacle.",
        f"Outlier fraction median {num(100 * result['outlier_fraction']['p50'] if result['outlier_fraction']['p50'] is not None else None)}%; "
        f"avoided cylinder's centre error median {num(result['cylinder_centre_error_m']['p50'])} m, p95 "
        f"{num(result['cylinder_centre_error_m']['p95'])} m.",
        f"This session flew {s['runs']} runs in {num(s['elapsed_s'])} s ({num(s['runs_per_minute'])} runs/min) on "
        f"{result['engine'].get('name')} with {result['workers']} workers.",
        f"Results in {result['out_dir']}/ (runs.csv, campaign.json" + (", figures/*.png)" if result.get("figures") else ")"),
    ]
    return "\n".join(lines)


# ---------------------------------------------------------------------------------------------------
# Figures
# ---------------------------------------------------------------------------------------------------

def campaign_figures(out_dir, records=None, spec=None):
    """Draws a campaign folder's figures into ``<out_dir>/figures/`` and returns their paths:
    success.png, clearance.png, cylinder_error.png, paths.png."""
    from matplotlib.figure import Figure

    out = pathlib.Path(out_dir)
    if records is None:
        records = list(_Journal(out / "runs.jsonl").records.values())
    names = [v.name for v in spec.variables] if spec is not None else sorted({k for r in records for k in r["values"]})
    (out / "figures").mkdir(exist_ok=True)
    ok = [r for r in records if r["status"] != "error"]
    paths = []

    def save(fig, name):
        path = out / "figures" / name
        save_figure_atomically(fig, path, dpi=110)
        paths.append(path)

    # Success against each variable: the share of runs without collision (and clear by half the
    # margin) per bin of a number or per value of a choice.
    columns = max(1, min(3, len(names)))
    rows = max(1, math.ceil(len(names) / columns))
    fig = Figure(figsize=(4.2 * columns, 3.2 * rows), layout="constrained")
    for k, name in enumerate(names):
        ax = fig.add_subplot(rows, columns, k + 1)
        values = [r["values"][name] for r in records]
        good = [r["status"] == "ok" for r in records]
        clear = [r["status"] == "ok" and (r["figures"]["min_clearance_m"] is None
                                          or r["figures"]["min_clearance_m"] >= r["figures"]["safety_margin_m"] / 2)
                 for r in records]
        if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values) and len(set(values)) > 5:
            edges = np.linspace(min(values), max(values), 9)
            which = np.clip(np.digitize(values, edges) - 1, 0, len(edges) - 2)
            centres = (edges[:-1] + edges[1:]) / 2
            n = np.bincount(which, minlength=len(centres))
            s = np.bincount(which, weights=good, minlength=len(centres))
            c = np.bincount(which, weights=clear, minlength=len(centres))
            has = n > 0
            ax.plot(centres[has], (s / np.maximum(n, 1))[has], "o-", label="no collision")
            ax.plot(centres[has], (c / np.maximum(n, 1))[has], "s--", label="clearance ≥ margin/2")
        else:
            labels = sorted({json.dumps(v) for v in values})
            n = [sum(json.dumps(v) == l for v in values) for l in labels]
            s = [sum(g for v, g in zip(values, good) if json.dumps(v) == l) for l in labels]
            c = [sum(g for v, g in zip(values, clear) if json.dumps(v) == l) for l in labels]
            x = np.arange(len(labels))
            ax.bar(x - 0.2, np.divide(s, n), 0.4, label="no collision")
            ax.bar(x + 0.2, np.divide(c, n), 0.4, label="clearance ≥ margin/2")
            ax.set_xticks(x, [l.strip('"') for l in labels])
        ax.set_ylim(-0.02, 1.05)
        ax.set_xlabel(name)
        ax.set_ylabel("fraction of runs")
        ax.grid(alpha=0.3)
        if k == 0:
            ax.legend(fontsize=7, loc="lower left")
    fig.suptitle(f"Success against each variable ({len(records)} runs)")
    save(fig, "success.png")

    fig = Figure(figsize=(6.4, 4.2), layout="constrained")
    ax = fig.add_subplot()
    clearance = [r["figures"]["min_clearance_m"] for r in ok if r["figures"]["min_clearance_m"] is not None]
    if clearance:
        ax.hist(clearance, bins=30, color="tab:blue", alpha=0.8)
        margin = ok[0]["figures"]["safety_margin_m"]
        ax.axvline(margin / 2, color="tab:red", ls="--", label=f"half the safety margin ({margin / 2:g} m)")
        ax.axvline(0, color="k", lw=1)
        ax.legend()
    ax.set_xlabel("closest approach to an obstacle's footprint (m)")
    ax.set_ylabel("runs")
    ax.set_title("Clearance")
    save(fig, "clearance.png")

    fig = Figure(figsize=(6.4, 4.2), layout="constrained")
    ax = fig.add_subplot()
    pts = [(r["figures"]["first_sight_range_m"], r["figures"]["cylinder_centre_error_m"], r["figures"]["cylinder_radius_error_m"])
           for r in ok if r["figures"].get("first_sight_range_m") is not None and r["figures"].get("cylinder_centre_error_m") is not None]
    if pts:
        a = np.asarray(pts, dtype=float)
        ax.scatter(a[:, 0], a[:, 1], s=10, label="centre error")
        ax.scatter(a[:, 0], np.abs(a[:, 2]), s=10, marker="x", label="|radius error|")
        ax.legend()
    ax.set_xlabel("range of first sight: distance to the obstacle when the first cylinder appeared (m)")
    ax.set_ylabel("error against the truth of the same features (m)")
    ax.set_title("Avoided cylinder's error")
    save(fig, "cylinder_error.png")

    fig = Figure(figsize=(7.5, 6.0), layout="constrained")
    ax = fig.add_subplot()
    for r in sorted(ok, key=lambda r: bool(r["figures"]["collided"])):  # collisions drawn on top
        p = np.asarray(r["path"], dtype=float)
        if p.size:
            colour = "tab:red" if r["figures"]["collided"] else "tab:blue"
            ax.plot(p[:, 1], p[:, 0], color=colour, lw=0.9 if r["figures"]["collided"] else 0.6,
                    alpha=0.9 if r["figures"]["collided"] else 0.3)
        for o in r.get("obstacles") or []:
            _draw_footprint(ax, o)
    ax.set_aspect("equal")
    ax.set_xlabel("east (m)")
    ax.set_ylabel("north (m)")
    ax.set_title("Every flown path (red: collision) and the obstacles' footprints")
    ax.grid(alpha=0.3)
    save(fig, "paths.png")
    return paths


def _draw_footprint(ax, o):
    n, e = _float(o["north"]), _float(o["east"])
    if o["shape"] == "cylinder":
        t = np.linspace(0, 2 * np.pi, 48)
        r = _float(o["radius"])
        ax.plot(e + r * np.sin(t), n + r * np.cos(t), color="0.3", lw=0.4, alpha=0.25)
        return
    yaw = math.radians(_float(o["yaw_deg"]))
    hn, he = _float(o["size_north"]) / 2, _float(o["size_east"]) / 2
    corners = np.array([[hn, he], [hn, -he], [-hn, -he], [-hn, he], [hn, he]])
    rot = np.array([[math.cos(yaw), -math.sin(yaw)], [math.sin(yaw), math.cos(yaw)]])
    c = corners @ rot.T
    ax.plot(e + c[:, 1], n + c[:, 0], color="0.3", lw=0.4, alpha=0.25)
