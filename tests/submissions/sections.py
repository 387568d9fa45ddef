"""The terminal report cut into its questions' detail sections, for tests that read them."""

from __future__ import annotations


def detail_sections(report: str) -> dict[str, str]:
    """Question id -> its detail section in the terminal report."""
    sections, current = {}, None
    for line in report.splitlines():
        head = line.split(" ", 1)[0]
        if (
            head
            and head[0].isdigit()
            and "." in head
            and line.rstrip().endswith(tuple(f"/ {p:g}" for p in (2, 3, 4)))
        ):
            current = head
            sections[current] = ""
        elif line.startswith("Notebook cells"):
            current = None
        elif current:
            sections[current] += line + "\n"
    return sections
