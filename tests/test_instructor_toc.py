"""The instructor edition's table of contents: the student toc plus the solutions, once each."""

import importlib.util
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("instructor_toc", ROOT / "scripts/instructor_toc.py")
instructor_toc = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(instructor_toc)

TOC = {
    "format": "jb-book",
    "root": "intro",
    "parts": [
        {"caption": "The lesson", "chapters": [{"file": "chapters/02_polynomials"}]},
        {"caption": "Exercises", "chapters": [{"file": "exercises/ex1_cubic"}]},
        {"caption": "Reference", "chapters": [{"file": "bibliography"}]},
    ],
}


def _book(tmp_path, names):
    (tmp_path / "solutions").mkdir()
    for name in names:
        (tmp_path / "solutions" / f"{name}.ipynb").write_text("{}")
    return tmp_path


def test_solutions_follow_the_exercises_in_name_order(tmp_path):
    out = instructor_toc.instructor_toc(TOC, _book(tmp_path, ["ex2_flat", "ex1_cubic"]))
    captions = [p["caption"] for p in out["parts"]]
    assert captions == ["The lesson", "Exercises", instructor_toc.CAPTION, "Reference"]
    files = [c["file"] for c in out["parts"][2]["chapters"]]
    assert files == ["solutions/ex1_cubic", "solutions/ex2_flat"]
    assert TOC["parts"][1]["caption"] == "Exercises" and len(TOC["parts"]) == 3  # input untouched


def test_a_solution_already_listed_is_not_listed_twice(tmp_path):
    toc = {**TOC, "parts": [*TOC["parts"], {"chapters": [{"file": "solutions/ex1_cubic"}]}]}
    out = instructor_toc.instructor_toc(toc, _book(tmp_path, ["ex1_cubic"]))
    assert out == toc


def test_the_real_toc_gains_every_solution(tmp_path):
    out_file = tmp_path / "toc.yml"
    instructor_toc.main(str(ROOT / "_toc.yml"), str(out_file))
    text = out_file.read_text()
    for solution in sorted((ROOT / "solutions").glob("*.ipynb")):
        assert f"file: solutions/{solution.stem}" in text
    assert "file: exercises/" in text or not list((ROOT / "exercises").glob("*.ipynb"))
