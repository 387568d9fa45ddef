"""Author-year citations (book/citations.py): labels that read as names and years, not keys."""

import sys
from pathlib import Path

import pytest
from pybtex.database import parse_file

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "book"))
import citations  # noqa: E402  (book/citations.py, a Sphinx extension loaded from its folder)


@pytest.fixture(scope="module")
def entries():
    return parse_file(str(ROOT / "references.bib")).entries


@pytest.mark.parametrize(
    "key, label",
    [
        ("fliess1995flatness", "Fliess et al., 1995"),  # four authors
        ("vannieuwstadt1998", "van Nieuwstadt and Murray, 1998"),  # a "von" part kept
        ("lynch2017", "Lynch and Park, 2017"),
    ],
)
def test_labels_name_the_authors_and_the_year(entries, key, label):
    assert citations.author_year_label(entries[key]) == label


def test_one_author_and_year_twice_gets_a_and_b(entries):
    twice = [entries["lynch2017"], entries["lynch2017"], entries["mellinger2011"]]
    labels = list(citations.AuthorYearLabels().format_labels(twice))
    assert labels == ["Lynch and Park, 2017a", "Lynch and Park, 2017b", "Mellinger and Kumar, 2011"]


def test_references_are_in_round_brackets_separated_by_semicolons():
    style = citations.RoundAuthorYear()
    assert (style.bracket_parenthetical.left, style.bracket_parenthetical.right) == ("(", ")")
    assert style.bracket_parenthetical.sep == "; "
