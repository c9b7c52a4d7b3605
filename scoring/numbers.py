"""How a figure is written for people: the BS page, the score table, the compare page and
the exports all write a number with this one rule, so that a figure reads the same
everywhere (a LaTeX export of an ME of 1.24e-07 is not `0.0000`)."""

from __future__ import annotations

import math
import re

SIGNIFICANT_DIGITS = 4
# Between these magnitudes a figure is written with one decimal (12345.6 s of running time
# reads better than 1.235e+04); beyond them in scientific notation.
PLAIN_FROM = 1e4
PLAIN_BELOW = 1e6
_SIGNIFICANT = f".{SIGNIFICANT_DIGITS}g"  # the format, made once: a table page asks ~11,000


def figure_text(value: float | None) -> str:
    """4 significant digits (`0.3858`, `1.24e-07`), one decimal from 10^4 to 10^6, scientific
    notation beyond; `—` for a missing figure, `nan` / `inf` as such."""
    if value is None:
        return "—"
    if not math.isfinite(value):
        return str(value)
    value = value + 0.0  # no "-0"
    if PLAIN_FROM <= abs(value) < PLAIN_BELOW:
        return f"{value:.1f}"
    return format(value, _SIGNIFICANT)


_EXPONENT = re.compile(r"^(-?[0-9.]+)e([+-])0*([0-9]+)$")


def figure_latex(value: float | None) -> str:
    """`figure_text` as LaTeX typesets it: `$1.24\\times10^{-7}$`, `$-$0.3858`, `--` when
    missing (LaTeX has no NaN: a non-finite figure is missing too)."""
    if value is None or not math.isfinite(value):
        return "--"
    text = figure_text(value)
    match = _EXPONENT.match(text)
    if match:
        mantissa, exponent_sign, exponent = match.groups()
        power = f"-{exponent}" if exponent_sign == "-" else exponent
        return rf"${mantissa}\times10^{{{power}}}$"
    return "$-$" + text[1:] if text.startswith("-") else text
