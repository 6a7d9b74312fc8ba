"""Robustness corpus, profile side: damaged SIMPACK files generated from the shipped Manchester profiles.

Every case is read faithfully or refused: the refusal is a DataError (exit 65) whose message names
the file and, where the problem sits on a line, that line. Today's silently-wrong cases (a
truncated rail, a shuffled rail keeping 8 of 495 points, NaN in y, a wheel 1000x too large)
are among them.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from contact_models.errors import EX_DATAERR, DataError
from contact_models.geometry.simpack import (MAX_FILE_BYTES, ProfileKindError, SimpackFormatError, mbench_profiles,
                                             read_simpack_profile)

WHEEL, RAIL = mbench_profiles()
FILES = {"wheel": WHEEL, "rail": RAIL}
R0 = 0.46


def _read(kind: str, path: Path, **kw):
    if kind == "wheel":
        return read_simpack_profile(path, nominal_radius=R0, expect="wheel", **kw)
    return read_simpack_profile(path, expect="rail", **kw)


def _lines(kind: str) -> list[str]:
    return FILES[kind].read_text().splitlines()


def _point_lines(lines: list[str]) -> list[int]:
    """Indexes of the point lines (between point.begin and point.end, not comments)."""
    begin = next(i for i, t in enumerate(lines) if t.strip() == "point.begin")
    end = next(i for i, t in enumerate(lines) if t.strip() == "point.end")
    return [i for i in range(begin + 1, end) if lines[i].split("!")[0].strip()]


def assert_refused(kind, path, line: int | None = None, words: str = "") -> SimpackFormatError:
    with pytest.raises(SimpackFormatError) as ei:
        _read(kind, path)
    e = ei.value
    assert isinstance(e, DataError) and e.exit_code == EX_DATAERR
    msg = str(e)
    assert msg.startswith(f"{path}: ") and "\n" not in msg, msg
    if line is not None:
        assert e.line == line and f": line {line}: " in msg, msg
    assert words in msg, msg
    return e


def _write(tmp_path, kind, lines, name=None) -> Path:
    p = tmp_path / (name or FILES[kind].name)
    p.write_text("\n".join(lines) + "\n")
    return p


KINDS = ["wheel", "rail"]


def test_the_shipped_profiles_read(tmp_path):
    for kind in KINDS:
        prof = _read(kind, FILES[kind])
        assert prof.u.size == len(_point_lines(_lines(kind)))     # every point kept


# -- truncation ------------------------------------------------------------------------------------------
@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("frac", [0.0, 0.02, 0.3, 0.5, 0.9, 0.999])
def test_truncated(tmp_path, kind, frac):
    lines = _lines(kind)
    pts = _point_lines(lines)
    cut = pts[0] + int(frac * len(pts))
    begin = next(i for i, t in enumerate(lines) if t.strip() == "point.begin")
    p = _write(tmp_path, kind, lines[:cut])
    assert_refused(kind, p, begin + 1, "point.begin without point.end")


@pytest.mark.parametrize("kind", KINDS)
def test_truncated_mid_line(tmp_path, kind):
    lines = _lines(kind)
    i = _point_lines(lines)[len(_point_lines(lines)) // 2]
    p = _write(tmp_path, kind, lines[:i] + [lines[i].split()[0]])
    assert_refused(kind, p, i + 1, "expected 'y z [weight]'")


# -- order -----------------------------------------------------------------------------------------------
@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_shuffled(tmp_path, kind, seed):
    lines = _lines(kind)
    pts = _point_lines(lines)
    order = np.random.default_rng(seed).permutation(len(pts))
    new = list(lines)
    for dst, src in zip(pts, order):
        new[dst] = lines[pts[src]]
    p = _write(tmp_path, kind, new)
    assert_refused(kind, p, None, "monotonically")


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("where", [0.1, 0.5, 0.95])
def test_two_points_swapped(tmp_path, kind, where):
    lines = _lines(kind)
    pts = _point_lines(lines)
    k = int(where * (len(pts) - 2))
    a, b = pts[k], pts[k + 1]
    lines[a], lines[b] = lines[b], lines[a]
    p = _write(tmp_path, kind, lines)
    e = assert_refused(kind, p, None, "monotonically")
    assert e.line in (a + 1, b + 1, pts[k + 2] + 1)    # at the swap


@pytest.mark.parametrize("kind", KINDS)
def test_vertical_step(tmp_path, kind):
    lines = _lines(kind)
    pts = _point_lines(lines)
    i = pts[len(pts) // 2]
    y, z = lines[i].split()[:2]
    lines.insert(i + 1, f"{y} {float(z) + 0.5:.6f}")
    p = _write(tmp_path, kind, lines)
    assert_refused(kind, p, i + 2, "vertical step")


@pytest.mark.parametrize("kind", KINDS)
def test_exact_duplicates_are_merged(tmp_path, kind):
    lines = _lines(kind)
    pts = _point_lines(lines)
    for i in sorted((pts[3], pts[len(pts) // 2], pts[-2]), reverse=True):
        lines.insert(i + 1, lines[i])
    prof = _read(kind, _write(tmp_path, kind, lines))
    ref = _read(kind, FILES[kind])
    assert np.array_equal(prof.u, ref.u) and np.array_equal(prof.z, ref.z)


# -- values ----------------------------------------------------------------------------------------------
@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("col,bad", [(0, "nan"), (1, "nan"), (0, "inf"), (1, "-inf"), (1, "NaN"), (0, "1e999"),
                                     (1, "abc"), (0, "1,5")])
def test_non_finite_or_not_a_number(tmp_path, kind, col, bad):
    lines = _lines(kind)
    i = _point_lines(lines)[17]
    parts = lines[i].split()
    parts[col] = bad
    lines[i] = "  ".join(parts)
    p = _write(tmp_path, kind, lines)
    assert_refused(kind, p, i + 1, bad)


# -- settings: units, mirrors, processing ---------------------------------------------------------------
def _set(lines, key, value):
    pat = re.compile(rf"^(\s*){re.escape(key)}\s*=.*$")
    for i, t in enumerate(lines):
        if pat.match(t.split("!")[0]) and not t.strip().startswith("!"):
            lines[i] = f"    {key} = {value}"
            return lines
    i = next(i for i, t in enumerate(lines) if t.strip() == "point.begin")
    return lines[:i] + [f"    {key} = {value}"] + lines[i:]


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("key,value,words", [
    ("units.len.f", "+1.000000000000000e+00", "units.len.f = 1"),     # mm read as m: 1000x too large
    ("units.len.f", "1e6", "units.len.f = 1e+06"),                     # 1000x too small
    ("units.len.f", "0", "expected a positive factor"),
    ("units.len.f", "-1000", "expected a positive factor"),
    ("units.len.f", "abc", "expected a number"),
    ("units.len.f", "nan", "expected a finite number"),
    ("mirror.y", "2", "expected 0 or 1"),
    ("mirror.z", "-1", "expected 0 or 1"),
    ("rotate", "0.1", "rotate"),
    ("approx.smooth", "0.5", "approx.smooth"),
    ("bound.y.min", "-10", "clipping"),
    ("shift.y", "inf", "expected a finite number"),
])
def test_bad_settings(tmp_path, kind, key, value, words):
    p = _write(tmp_path, kind, _set(_lines(kind), key, value))
    assert_refused(kind, p, None, words)


@pytest.mark.parametrize("kind", KINDS)
def test_a_folded_size_in_metres_is_named(tmp_path, kind):
    e = assert_refused(kind, _write(tmp_path, kind, _set(_lines(kind), "units.len.f", "1")), None, "PLAUSIBLE_SIZE")
    assert "check units.len.f" in str(e)


# -- kind ------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("given,expected", [("wheel", "rail"), ("rail", "wheel")])
def test_wrong_kind_names_what_was_expected(given, expected):
    with pytest.raises(ProfileKindError) as ei:
        _read(expected, FILES[given])
    e = ei.value
    assert (e.expected, e.found) == (expected, given) and e.exit_code == EX_DATAERR
    assert f"is a {given} profile, expected a {expected} profile" in str(e) and str(FILES[given]) in str(e)
    assert f"--{e.expected}: {e}".startswith(f"--{expected}: {FILES[given]}: line ")   # how a CLI names its option


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("type_value,words", [("2", "expected 0 (rail) or 1 (wheel)"), ("x", "expected 0 (rail)")])
def test_bad_header_type(tmp_path, kind, type_value, words):
    lines = [re.sub(r"type\s*=\s*[01]", f"type = {type_value}", t, count=1) if "0=rail" in t else t
             for t in _lines(kind)]
    assert_refused(kind, _write(tmp_path, kind, lines), None, words)


# -- the file itself -----------------------------------------------------------------------------------
@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("what", ["binary", "gzip", "empty", "no-header", "no-points", "three-points",
                                  "two-point-blocks", "end-without-begin", "latin-1-comment", "utf-16"])
def test_bad_file(tmp_path, kind, what):
    lines = _lines(kind)
    pts = _point_lines(lines)
    p = tmp_path / FILES[kind].name
    if what == "binary":
        p.write_bytes(bytes(range(256)) * 8)
        assert_refused(kind, p, None, "binary data")
    elif what == "gzip":
        import gzip
        p.write_bytes(gzip.compress(FILES[kind].read_bytes()))
        assert_refused(kind, p, None, "")
    elif what == "utf-16":
        p.write_bytes(FILES[kind].read_text().encode("utf-16"))
        assert_refused(kind, p, None, "binary data")
    elif what == "empty":
        p.write_text("")
        assert_refused(kind, p, None, "no 'type = 0|1'")
    elif what == "no-header":
        assert_refused(kind, _write(tmp_path, kind, [t for t in lines if "0=rail" not in t]), None, "no 'type = 0|1'")
    elif what == "no-points":
        assert_refused(kind, _write(tmp_path, kind, [t for i, t in enumerate(lines) if i not in pts]), None,
                 "at least 4 points between point.begin and point.end, got 0")
    elif what == "three-points":
        keep = set(pts[:3])
        assert_refused(kind, _write(tmp_path, kind, [t for i, t in enumerate(lines) if i not in pts or i in keep]),
                 None, "and point.end, got 3")
    elif what == "two-point-blocks":
        end = next(i for i, t in enumerate(lines) if t.strip() == "point.end")
        assert_refused(kind, _write(tmp_path, kind, lines[:end + 1] + ["point.begin", "1 2", "point.end"]), end + 2,
                 "a second point.begin")
    elif what == "end-without-begin":
        assert_refused(kind, _write(tmp_path, kind, ["point.end"] + lines), 1, "point.end without point.begin")
    else:  # a non-UTF-8 byte in a comment is harmless: the file reads the same
        assert what == "latin-1-comment"
        p.write_bytes(FILES[kind].read_bytes().replace(b"! File Name", b"! Fil\xe9 Name", 1))
        ref = _read(kind, FILES[kind])
        prof = _read(kind, p)
        assert np.array_equal(prof.u, ref.u) and np.array_equal(prof.z, ref.z)


def test_huge_file(tmp_path):
    p = tmp_path / "huge.prr"
    with open(p, "wb") as fh:       # sparse: no disk space used
        fh.truncate(MAX_FILE_BYTES + 1)
    assert_refused("rail", p, None, "MAX_FILE_BYTES")


def test_missing_file(tmp_path):
    assert_refused("rail", tmp_path / "nope.prr", None, "cannot read")
