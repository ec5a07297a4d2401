"""configs/paper against romeo-paper.tex itself: every cell, row label, header, caption
and label, as printed (skipped when the .tex is not beside the repository)."""

from __future__ import annotations

import re

import pytest

from romeo_harness.core.config import REPO_ROOT
from romeo_harness.report.tables.published import load_paper_table, load_paper_tables

TEX = REPO_ROOT.parent / "shared" / "docs" / "romeo-paper.tex"
# The paper's datasets in its column order; its appendix tables follow the same order.
PAPER_DATASETS = [c.key for c in load_paper_table("vo_main").columns if not c.mean_of]
# The tabulars of the .tex in document order.
ORDER = ["depth_compare", "vo_main", "slam_main", "ablation", "efficiency",
         *(f"per_sequence_{d}.{p}" for d in PAPER_DATASETS for p in ("vo", "slam"))]
# The two cells printed with a typo, read as noted in their files' notes.
TYPOS = {"1.14//8.56": "1.14/8.56", "0.156/ 0.174": "0.156/0.174"}
_RULES = re.compile(r"\\(toprule|midrule|bottomrule|hline|cline\{[^}]*\}|cmidrule\{[^}]*\})")


def _plain(text: str) -> str:
    text = text.replace(r"\underline{~}", "_")
    for _ in range(3):
        text = re.sub(r"\\(textbf|underline|baseline)\{([^{}]*)\}", r"\2", text)
    return " ".join(text.split())


def _braced(tex: str, start: int) -> str:
    """The text of the brace group opening at ``start``."""
    depth, i = 0, start
    while True:
        depth += {"{": 1, "}": -1}.get(tex[i], 0)
        i += 1
        if depth == 0:
            return tex[start + 1: i - 1]


@pytest.fixture(scope="module")
def tex() -> str:
    if not TEX.is_file():
        pytest.skip(f"{TEX} not found")
    return TEX.read_text(encoding="utf-8")


@pytest.fixture(scope="module")
def printed(tex):
    """table name -> (rows of plain cells, the environment's caption, its labels)."""
    out = {}
    tabulars = list(re.finditer(r"\\begin\{tabular\}\{[^\n]*?\}\n(.*?)\\end\{tabular\}", tex, re.S))
    assert len(tabulars) == len(ORDER)
    for name, match in zip(ORDER, tabulars):
        env_start = tex.rindex(r"\begin{table", 0, match.start())
        env_end = tex.index(r"\end{table", match.end())
        env = tex[env_start:env_end]
        caption = " ".join(_braced(env, env.index(r"\caption{") + len(r"\caption")).split())
        labels = re.findall(r"\\label\{([^}]*)\}", env)
        rows = []
        for line in re.split(r"\\\\", _RULES.sub("", match.group(1))):
            cells = [_plain(c) for c in re.split(r"(?<!\\)&", line)]
            if any(cells):
                rows.append(cells)
        out[name] = (rows, caption, labels)
    return out


def test_every_table_is_transcribed_exactly(printed) -> None:
    tables = load_paper_tables()
    for name in ORDER:
        table = tables[name]
        rows, caption, labels = printed[name]
        assert table.caption == caption, name
        if table.per_sequence:
            part_labels = [t.label for t in tables.values()
                           if t.path == table.path and t.label is not None]
            assert part_labels == labels, name
        else:
            assert labels == [table.label], name
        data = rows[-len(table.rows):]
        n_attr = len(table.attribute_columns)
        for row, cells in zip(table.rows, data):
            assert row.display == cells[0], (name, row.method)
            for (key, _), mark in zip(table.attribute_columns, cells[1:1 + n_attr]):
                value = row.attributes[key]
                expected = mark == r"\checkmark" if isinstance(value, bool) else (mark or None)
                assert value == expected, (name, row.method, key)
            texts = [TYPOS.get(c, c) for c in cells[1 + n_attr:]]
            assert [c.text for c in row.cells] == texts, (name, row.method)


def test_per_sequence_headers_are_the_printed_ones(printed) -> None:
    tables = load_paper_tables()
    for name in ORDER[5:]:
        table = tables[name]
        header = printed[name][0][0]
        assert header[0] == table.metadata["header"], name
        shown = table.metadata["printed_sequences"] or [c.paper for c in table.columns[:-1]]
        assert header[1:] == [*shown, "average"], name
