"""Sphinx extension: author-year citations, in the text and in the bibliography.

Loaded through ``sphinx.local_extensions`` in ``_config.yml``. sphinxcontrib-bibtex cites by
author and year with its ``author_year`` reference style, but in square brackets, and labels the
bibliography with alpha keys such as ``[FLevineMR95]``. This registers

* ``author_year_round``: ``{cite:p}`` gives "(Lynch and Park, 2017)", ``{cite:t}`` gives
  "Lynch and Park (2017)", several works are separated by semicolons;
* ``author_year``, a pybtex style whose labels read the same way ("Lynch and Park, 2017"),
  sorted by author, year and title.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field

from pybtex.plugin import register_plugin as register_pybtex_plugin
from pybtex.richtext import Text
from pybtex.style.formatting.unsrt import Style as UnsrtStyle
from pybtex.style.labels import BaseLabelStyle
from sphinxcontrib.bibtex.plugin import register_plugin
from sphinxcontrib.bibtex.style.referencing import BracketStyle
from sphinxcontrib.bibtex.style.referencing.author_year import AuthorYearReferenceStyle


def _round() -> BracketStyle:
    return BracketStyle(left="(", right=")", sep="; ")


@dataclass
class RoundAuthorYear(AuthorYearReferenceStyle):
    """Author-year references in round brackets."""

    bracket_parenthetical: BracketStyle = field(default_factory=_round)
    bracket_textual: BracketStyle = field(default_factory=_round)
    bracket_author: BracketStyle = field(default_factory=_round)
    bracket_label: BracketStyle = field(default_factory=_round)
    bracket_year: BracketStyle = field(default_factory=_round)


def _surname(person) -> str:
    latex = " ".join(person.prelast_names + person.last_names)
    return Text.from_latex(latex).render_as("text")


def author_year_label(entry) -> str:
    """``"Fliess et al., 1995"``, ``"Lynch and Park, 2017"``, ``"Lynch, 2017"``."""
    people = entry.persons.get("author") or entry.persons.get("editor") or []
    names = [_surname(p) for p in people]
    if len(names) > 2:
        who = f"{names[0]} et al."
    else:
        who = " and ".join(names) or entry.fields.get("title", entry.key)
    return f"{who}, {entry.fields.get('year', 'n.d.')}"


class AuthorYearLabels(BaseLabelStyle):
    def format_labels(self, sorted_entries):
        labels = [author_year_label(entry) for entry in sorted_entries]
        repeated, seen = Counter(labels), Counter()
        for label in labels:  # two works of one author and year: 2017a, 2017b
            seen[label] += 1
            suffix = "abcdefghijklmnopqrstuvwxyz"[seen[label] - 1] if repeated[label] > 1 else ""
            yield label + suffix


class AuthorYearStyle(UnsrtStyle):
    default_label_style = AuthorYearLabels
    default_sorting_style = "author_year_title"


def setup(app):
    register_plugin("sphinxcontrib.bibtex.style.referencing", "author_year_round", RoundAuthorYear)
    register_pybtex_plugin("pybtex.style.formatting", "author_year", AuthorYearStyle)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
