"""scenarios/README.md's key tables held to the scenario reader (the C++ one, through
sightline.scenario): every key the reader writes is documented, every documented key exists, every
documented default is the reader's, and every documented range is the one the reader enforces, at
its bounds and just past them. A key added, renamed, re-defaulted or re-ranged on one side only
fails here."""

import math
import pathlib
import re

import pytest

import sightline

README = pathlib.Path(__file__).resolve().parents[2] / "scenarios" / "README.md"
# Sections whose rows are keys under this prefix ("" : the row gives the whole path). The obstacle
# table documents a new obstacle's defaults, not the built-in building's, so it is checked for
# keys and ranges but not defaults.
SECTIONS = {"Top level": "", "`terrain`": "terrain.", "`obstacles[i]`": "obstacles[0].", "`camera`": "camera.",
            "`vehicle`": "vehicle.", "`telemetry_noise`, `image_noise`, `lighting`": "", "`tracking`": "tracking.",
            "`harris`": "harris.", "`features`": "features.", "`localization`": "localization.",
            "`mapping`": "mapping.", "`avoidance`": "avoidance."}
NO_DEFAULTS = {"`obstacles[i]`"}
# Keys the reader takes but does not write back: alternatives to what it writes (fov_deg to fx, fy,
# cx, cy) and keys of the other terrain kinds.
ALTERNATIVES = {"camera.fov_deg", "terrain.path", "terrain.origin_north", "terrain.origin_east", "terrain.cell_size",
                "terrain.height_scale", "terrain.height_offset"}
# Ranges that need a context the default scenario does not have: the overrides that give it.
CONTEXT = {"obstacles[0].radius": lambda v: {"obstacles": [{"shape": "cylinder", "radius": v}]}}
NO_RANGE_CHECK = {"terrain.cell_size": "applies to a heightmap terrain, which needs an image file"}


def _rows():
    """(section, full key, default cell, range cell) for every key of every table."""
    section = None
    for line in README.read_text(encoding="utf-8").splitlines():
        if line.startswith("### "):
            title = line[4:].strip()
            section = next((s for s in SECTIONS if title.startswith(s)), None)
            continue
        if section is None or not line.startswith("| `"):
            continue
        cells = [c.strip() for c in re.split(r"(?<!\\)\|", line.strip().strip("|"))]  # "\|" stays in its cell
        keys = re.findall(r"`([^`]+)`", cells[0])
        defaults = cells[3]
        for i, key in enumerate(keys):
            yield section, SECTIONS[section] + key, defaults, cells[4], i, len(keys)


ROWS = list(_rows())


def _leaves(value, prefix=""):
    """Every leaf key path of the scenario JSON (lists of numbers are leaves)."""
    if isinstance(value, dict):
        for k, v in value.items():
            yield from _leaves(v, f"{prefix}{k}" if not prefix else f"{prefix}.{k}")
    else:
        yield prefix


def _get(tree, path):
    for part in re.findall(r"[^.\[\]]+", path):
        tree = tree[int(part)] if isinstance(tree, list) else tree[part]
    return tree


def _exists(tree, path):
    try:
        _get(tree, path)
        return True
    except (KeyError, IndexError, TypeError):
        return False


def test_every_key_the_reader_writes_is_documented_and_every_documented_key_exists():
    default = sightline.scenario()
    documented = {key for _, key, *_ in ROWS}
    assert len(documented) > 80
    written = {k for k in _leaves(default) if not k.startswith(("obstacles", "waypoints"))}
    assert sorted(written - documented) == []
    obstacle = _leaves(default["obstacles"][0], "obstacles[0]")
    for key in sorted(documented):
        assert _exists(default, key) or key in ALTERNATIVES or key in CONTEXT or key.startswith("obstacles[0]."), (
            f"scenarios/README.md documents {key}, which the reader does not write")
    assert {k for k in obstacle} <= documented | {"obstacles[0].radius"}


def _default_token(cell, index, count):
    """The README's default for the index-th of count keys in a row; None when it is descriptive."""
    cell = re.sub(r"\([^)]*\)", "", cell).strip()  # "0.0001 (library: 0.01)" -> "0.0001"
    tokens = [t.strip() for t in cell.split(",")] if count > 1 else [cell]
    if len(tokens) != count:
        return None
    token = tokens[index].replace("−", "-")
    if token.startswith("`") and token.endswith("`"):
        return ("literal", token.strip("`"))
    if re.fullmatch(r"-?[0-9.]+…?", token):
        return ("number", token)
    return None


@pytest.mark.parametrize("row", [r for r in ROWS if r[0] not in NO_DEFAULTS], ids=lambda r: r[1])
def test_documented_defaults_are_the_readers(row):
    section, key, cell, _, index, count = row
    token = _default_token(cell, index, count)
    default = sightline.scenario()
    if token is None or key in ALTERNATIVES or isinstance(_get(default, key), dict):
        return  # descriptive ("from fov_deg", "the building"), or a map with a table of its own
    value = _get(default, key)
    if key == "waypoints":  # a list of [north, east, altitude]
        points = [[float(v) for v in p.split(",")] for p in re.findall(r"`\[([^\]]+)\]`", cell.replace("−", "-"))]
        assert points == value, (key, value, cell)
        return
    if key == "lighting.sun":  # documented as given; normalised on loading
        given = [float(v) for v in token[1].strip("[]").split(",")]
        norm = math.sqrt(sum(v * v for v in given))
        assert value == pytest.approx([v / norm for v in given], rel=1e-12), (key, value)
        return
    kind, text = token
    if kind == "number":
        if text.endswith("…"):  # a truncated number: its digits are the reader's value's first ones
            assert repr(float(value)).startswith(text[:-1]), (key, value, text)
        else:
            assert math.isclose(float(text), value, rel_tol=1e-12, abs_tol=1e-15), (key, value, text)
    elif text in ("true", "false"):
        assert value is (text == "true"), (key, value, text)
    elif text == "null":
        assert value is None, (key, value)
    elif text.startswith("["):
        assert [float(v) for v in text.strip("[]").split(",") if v.strip()] == value, (key, value, text)
    else:
        assert value == text, (key, value, text)


def _range(cell):
    """(low, low_inclusive, high, high_inclusive, integer, odd) of a documented range, or None."""
    cell = re.sub(r"\s+\([^)]*\)$", "", cell.replace("−", "-")).strip()  # "≥ 0 (0: off)" -> "≥ 0"
    odd = cell.startswith("odd, ")
    cell = cell.removeprefix("odd, ")
    number = r"-?[0-9.]+"
    if m := re.fullmatch(rf"({number})\.\.({number})", cell):
        return float(m[1]), True, float(m[2]), True, True, odd
    if m := re.fullmatch(rf"([\[(])({number}), ({number})([\])])", cell):
        return float(m[2]), m[1] == "[", float(m[3]), m[4] == "]", False, odd
    if m := re.fullmatch(rf"(>|≥) ({number})", cell):
        return float(m[2]), m[1] == "≥", math.inf, False, False, odd
    return None


def _accepted(key, value):
    try:
        sightline.scenario(overrides=CONTEXT[key](value) if key in CONTEXT else {key: value})
        return True
    except sightline.Error as e:
        assert key.split(".")[-1].split("[")[0] in str(e) or "obstacles" in str(e), (key, value, str(e))
        return False


RANGED = [r for r in ROWS if _range(r[3]) is not None]


def test_the_range_tables_are_read():
    assert len(RANGED) > 50


@pytest.mark.parametrize("row", RANGED, ids=lambda r: r[1])
def test_documented_ranges_are_the_readers_at_their_bounds_and_just_past(row):
    _, key, _, cell, *_ = row
    if key in NO_RANGE_CHECK:
        return
    low, low_in, high, high_in, integer, odd = _range(cell)
    default = sightline.scenario()
    if _exists(default, key) and isinstance(_get(default, key), int) and not isinstance(_get(default, key), bool):
        integer = True
    step = 1 if integer else 1e-9 * max(1.0, abs(low))
    if odd:  # an odd integer range: its odd bounds are in, the next odd numbers out
        assert _accepted(key, int(low)) and _accepted(key, int(high)), key
        assert not _accepted(key, int(low) - 2) and not _accepted(key, int(high) + 2), key
        assert not _accepted(key, int(low) + 1), f"{key}: an even value was accepted"
        return
    bound = int(low) if integer else low
    assert _accepted(key, bound) == low_in, (key, bound)
    assert not _accepted(key, bound - step), (key, bound - step)
    if not low_in:
        assert _accepted(key, bound + step), (key, bound + step)
    if math.isfinite(high):
        step = 1 if integer else 1e-9 * max(1.0, abs(high))
        bound = int(high) if integer else high
        assert _accepted(key, bound) == high_in, (key, bound)
        assert not _accepted(key, bound + step), (key, bound + step)
        if not high_in:
            assert _accepted(key, bound - step), (key, bound - step)
