"""The score table's exports whatever the titles hold (stored before text was checked, or by
the admin): CSV lines a spreadsheet cannot split into formulas, and LaTeX that compiles with
plain pdflatex (when it is installed: `make test` installs texlive-latex-base)."""

from __future__ import annotations

import csv
import io
import shutil
import subprocess

import pytest

from scoring.engine.latex import latex_text
from scoring.models import TableEntry
from scoring.score_table import EXPORT_MAX_ROWS, score_table, table_csv, table_latex
from tests.scoring.factories_table import scored_bs

pytestmark = pytest.mark.django_db

HOSTILE_TITLES = [
    "Benign\r=cmd|' /C calc'!A0",
    "Two\nlines\r\n+SUM(A1:A9)\n@x\r-1",
    "Full-width ＝ sign",
    "[first] in its cell",
    "Ünïcødé Łódź Straße Ærø Việt — “quotes” ½ σ Ω",
    "漢字 😀 \u202eevil\u202c \u200b zero-width",
    "\x1b[2J\x07\x08\x7f\x85\u2028 controls",
    "\\input{/etc/passwd} \\write18{id} ^^41 %comment $x$ #1 & _ ~ < > |",
    "ends in a backslash \\",
]


def _whole(**kwargs):
    return score_table(user=None, page=1, page_size=EXPORT_MAX_ROWS, **kwargs)


def _hostile_table() -> None:
    for number, title in enumerate(HOSTILE_TITLES):
        scored_bs(title=f"#{number}", authors="A. Author\r=1+1")
        TableEntry.objects.filter(title=f"#{number}").update(title=title)


def test_csv_quotes_a_cr_and_guards_every_line_of_a_field():
    _hostile_table()
    text = table_csv(_whole())
    # A spreadsheet splits lines at CR, LF and CRLF: each line it would see outside a
    # quoted field is a record of ours, and no line of any field starts a formula.
    records = list(csv.reader(io.StringIO(text, newline="")))
    assert len(records) == 1 + len(HOSTILE_TITLES)
    assert all(len(record) == len(records[0]) for record in records)
    titles = {record[1] for record in records[1:]}
    assert "Benign\r'=cmd|' /C calc'!A0" in titles
    assert "Two\nlines\r\n'+SUM(A1:A9)\n'@x\r'-1" in titles
    for record in records[1:]:
        for field in record[1:3]:
            for line in field.replace("\r\n", "\n").replace("\r", "\n").split("\n"):
                assert not line.startswith(("=", "+", "-", "@")), field
    # Outside quotes, every line break is one record's end.
    unquoted = "".join(text.split('"')[::2])
    assert "\r" not in unquoted and unquoted.count("\n") == len(records)


def test_latex_text_is_ascii_that_acts_as_nothing():
    assert latex_text("Foo＝Bar") == "Foo=Bar"
    assert latex_text("a\rb\nc\td\x1be") == "a b c d e"
    assert latex_text("Straße Łódź é") == r"Stra\ss{}e \L{}\'{o}d\'{z} \'{e}"
    assert latex_text("σ") == r"$\sigma$"
    assert latex_text("[x]") == "{[}x{]}"
    assert latex_text("漢\u202e") == "?"
    assert all(latex_text(title).isascii() for title in HOSTILE_TITLES)
    for title in HOSTILE_TITLES:
        assert "\r" not in latex_text(title) and "\n" not in latex_text(title)


def test_a_cr_in_the_filter_text_stays_inside_the_comment_line():
    _hostile_table()
    table = _whole(filters={"text": "x\r\\end{tabular}\n\\INJECTED\u2028\\INJECTED"})
    lines = table_latex(table).split("\n")
    assert not any("\r" in line or "\u2028" in line for line in lines)
    [comment] = [line for line in lines if "INJECTED" in line]
    assert comment.startswith("%") and comment.count("INJECTED") == 2


DOCUMENT = r"""\documentclass{article}
\IfFileExists{booktabs.sty}{\usepackage{booktabs}}{%
  \newcommand{\toprule}{\hline}\newcommand{\midrule}{\hline}\newcommand{\bottomrule}{\hline}}
\begin{document}
\input{table}
\end{document}
"""


@pytest.mark.skipif(shutil.which("pdflatex") is None, reason="pdflatex is not installed")
@pytest.mark.parametrize("group_by", [[], ["dataset"]])
def test_the_latex_export_of_a_hostile_table_compiles_with_plain_pdflatex(tmp_path, group_by):
    _hostile_table()
    table = _whole(group_by=group_by)
    (tmp_path / "table.tex").write_text(table_latex(table), encoding="utf-8")
    (tmp_path / "paper.tex").write_text(DOCUMENT, encoding="utf-8")
    done = subprocess.run(
        ["pdflatex", "-interaction=nonstopmode", "-halt-on-error", "-no-shell-escape", "paper"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        errors="replace",
        timeout=120,
    )
    log = (tmp_path / "paper.log").read_text(errors="replace")
    assert done.returncode == 0, log[-3000:]
    assert (tmp_path / "paper.pdf").stat().st_size > 0
    assert "Unicode character" not in log and "Missing" not in log
