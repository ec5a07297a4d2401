"""Numeric text tables: the project's one tokeniser, and the two parses of a table file.

The tokeniser (:func:`split_fields`, :func:`data_lines`) reads every text file of the
project: trajectories here, the dataset adapters' index and calibration files.

:func:`read_table` turns a file into a :class:`Table` of floats with the 1-based line of
each row. Its fast path hands a well-formed file (comments and a header only at the top,
then nothing but numbers) to numpy's C parser in one call and derives the line numbers
from the top's length; the careful path scans line by line and raises
:class:`~romeo_harness.core.errors.FormatError` at the first bad line. Any file the fast
path refuses, and any fault the caller's checks find in a fast table, goes through the
careful path, so every error names the same file, line and reason either way.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from pathlib import Path
from typing import NamedTuple, TypeVar

import numpy as np

from romeo_harness.core.errors import FormatError

FIELD_SEPARATORS = re.compile(r"[,\s]+")
TRAJECTORY_COMMENTS = "#%"  # '%': comment lines as MATLAB and Octave write them

T = TypeVar("T")


def split_fields(line: str) -> list[str]:
    """A line's fields: split on commas and/or whitespace, so CSV and space-separated files
    read alike; empty fields (doubled or trailing separators) are dropped."""
    return [tok for tok in FIELD_SEPARATORS.split(line) if tok]


def data_lines(text: str, comments: str = "#", skip_lines: int = 0) -> tuple[list[int], list[str]]:
    """(1-based line numbers, stripped text) of the lines that are not among the first
    ``skip_lines`` (headers without a comment mark), not blank and not comments (their
    first character is one of ``comments``)."""
    numbers, lines = [], []
    for number, line in enumerate(text.splitlines(), start=1):
        stripped = line.strip()
        if number > skip_lines and stripped and stripped[0] not in comments:
            numbers.append(number)
            lines.append(stripped)
    return numbers, lines


def is_float(token: str) -> bool:
    try:
        float(token)
    except ValueError:
        return False
    return True


def read_text(path: Path) -> str:
    """The file's text (a UTF-8 byte-order mark dropped), or a FormatError saying why not."""
    try:
        return path.read_text(encoding="utf-8-sig")
    except FileNotFoundError:
        raise FormatError(path, None, "file not found") from None
    except UnicodeDecodeError as exc:
        raise FormatError(path, None, f"not a text file ({exc.reason})") from None
    except OSError as exc:
        raise FormatError(path, None, f"cannot read ({exc.strerror})") from None


class Layout(NamedTuple):
    expected: str  # the line layout, as error messages quote it
    columns: tuple[int, ...]  # allowed value counts; a last -1: wider rows keep the first
    skip_header: bool = True  # a first data line without any number is a CSV header


class Table(NamedTuple):
    values: np.ndarray  # (N, C) float64, finite
    lines: np.ndarray  # (N,) 1-based line number of each row
    rows: list[str]  # the data lines' text


def read_table(path: Path, layout: Layout, build: Callable[..., T], *args: object) -> T:
    """``build(path, table, *args)`` on the fast parse of ``path``; when that parse refuses
    the file, or ``build`` raises a FormatError on its table, again on the careful parse,
    whose FormatError is the one raised."""
    text = read_text(path)
    table = fast_table(text, layout)
    if table is not None:
        try:
            return build(path, table, *args)
        except FormatError:
            pass  # the careful parse finds the same fault and words it as it always has
    return build(path, careful_table(path, text, layout), *args)


# What a file of plain numbers is made of: anything else below the top lines (nan, inf,
# a comment, an odd space or line break) leaves the file to the careful parse.
_NUMBER_BYTES = b"0123456789+-.eE,\t \n"


def fast_table(text: str, layout: Layout) -> Table | None:
    """The table of a well-formed file from one numpy C-parser call, or None.

    Well formed: blank, comment and header lines only at the top, then numbers only, the
    same count on every line and no blank line, so row i is line ``first + i``. The values
    are those of the careful parse, bit for bit: the same C parser reads the same fields.
    """
    start = _top_length(text, layout.skip_header)
    body = text[start:]
    if not body.isascii() or body.encode("ascii").translate(None, _NUMBER_BYTES):
        return None
    skipped = text.count("\n", 0, start)
    if len(text[:start].splitlines()) != skipped:
        return None  # a line break other than \n at the top: line numbers need splitlines
    rows = body.split("\n")
    if rows[-1] == "":
        rows.pop()
    width = len(split_fields(rows[0])) if rows else 0
    keep = _kept_columns(layout, width) if rows else None
    values = _c_parse(rows, width) if keep is not None else None
    if values is None or not np.isfinite(values[:, :keep]).all():
        return None
    return Table(values[:, :keep], np.arange(skipped + 1, skipped + 1 + len(rows)), rows)


def careful_table(path: Path, text: str, layout: Layout) -> Table:
    """The table of any file, line by line: raises at the first bad line, naming it."""
    numbers, lines = data_lines(text, TRAJECTORY_COMMENTS)
    if layout.skip_header and lines and _is_header(split_fields(lines[0])):
        numbers, lines = numbers[1:], lines[1:]
    if not lines:
        raise FormatError(path, None, f"no poses found; expected lines '{layout.expected}'")
    width = len(split_fields(lines[0]))
    keep = _kept_columns(layout, width)
    if keep is None:
        raise FormatError(path, numbers[0], f"{width} values, expected '{layout.expected}'")
    values = _c_parse(lines, width)
    if values is None:
        values = _parse_rows(path, numbers, lines, width, layout.expected)
    values = values[:, :keep]
    bad = np.flatnonzero(~np.isfinite(values).all(axis=1))
    if bad.size:
        raise FormatError(path, numbers[bad[0]], "NaN or infinite value; poses must be finite")
    return Table(values, np.asarray(numbers), lines)


def _top_length(text: str, skip_header: bool) -> int:
    """Characters taken by the blank and comment lines at the top and the first header."""
    start = 0
    while start < len(text):
        end = text.find("\n", start)
        end = len(text) if end < 0 else end + 1
        stripped = text[start:end].strip()
        if stripped and stripped[0] not in TRAJECTORY_COMMENTS:
            if not (skip_header and _is_header(split_fields(stripped))):
                break
            skip_header = False  # one header line, as in the careful parse
        start = end
    return start


def _kept_columns(layout: Layout, width: int) -> int | None:
    """How many of a row's ``width`` values are kept, or None when ``width`` is not allowed."""
    open_ended = layout.columns[-1] == -1
    allowed = [c for c in layout.columns if c != -1]
    if (not open_ended and width not in allowed) or width < min(allowed):
        return None
    return width if not open_ended else max(min(allowed), min(width, max(allowed)))


def _c_parse(lines: list[str], width: int) -> np.ndarray | None:
    """numpy's C parser on data lines; None unless every line gave ``width`` numbers."""
    delimiter = "," if "," in lines[0] else None
    try:
        values = np.loadtxt(lines, delimiter=delimiter, comments=None, ndmin=2, dtype=np.float64)
    except ValueError:
        return None
    return values if values.shape == (len(lines), width) else None


def _is_header(tokens: list[str]) -> bool:
    """A header line without '#': no token is a number (a malformed data line has some)."""
    return not any(is_float(tok) for tok in tokens)


def _parse_rows(path: Path, numbers: list[int], lines: list[str], width: int, expected: str) -> np.ndarray:
    """Line-by-line parse that raises at the first bad line."""
    values = np.empty((len(lines), width))
    for i, (number, line) in enumerate(zip(numbers, lines)):
        tokens = split_fields(line)
        if len(tokens) != width:
            raise FormatError(
                path, number, f"{len(tokens)} values, expected {width} like line {numbers[0]}"
            )
        try:
            values[i] = [float(tok) for tok in tokens]
        except ValueError:
            bad = next(tok for tok in tokens if not is_float(tok))
            raise FormatError(path, number, f"'{bad}' is not a number; expected '{expected}'") from None
    return values
