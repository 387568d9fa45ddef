"""``python -m autograder generate``: exercises from solutions, deterministically, and
solutions never touched."""

import json
import shutil
from pathlib import Path

import nbformat
import numpy as np
import pytest

from autograder.authoring import generate as gen
from autograder.authoring.generate import (
    GenerateError,
    exercise_notebook,
    imports_trajgen,
    stub_source,
)
from autograder.check.compare import decode
from autograder.cli import main
from autograder.exercises import EXERCISES

ROOT = Path(__file__).resolve().parents[1]
SOLUTIONS = sorted((ROOT / "solutions").glob("ex*.ipynb"))


def test_committed_exercises_and_public_cases_are_what_the_generator_writes():
    written = gen.generate(write=False)
    assert {w.path.name for w in written} == {p.name for p in SOLUTIONS} | {"public_cases.json"}
    stale = [str(w.path) for w in written if w.changed]
    assert not stale, f"run `python -m autograder generate`; stale: {stale}"


def test_generate_check_fails_when_an_exercise_was_edited(tmp_path, capsys):
    shutil.copytree(ROOT / "exercises", tmp_path / "exercises")
    target = tmp_path / "exercises" / "ex1_cubic.ipynb"
    target.write_text(target.read_text().replace("Question 1.2:", "Question 1.2 (edited):"))
    args = ["generate", "--check", "--exercises", str(tmp_path / "exercises")]
    assert main(args) == 1
    assert "differs" in capsys.readouterr().out
    assert "(edited)" in target.read_text()  # --check writes nothing


def test_generator_is_byte_for_byte_deterministic_and_never_touches_solutions(tmp_path):
    before = {p: (p.read_bytes(), p.stat().st_mtime_ns) for p in SOLUTIONS}
    first, second = tmp_path / "a", tmp_path / "b"
    gen.generate(exercises=first, data=tmp_path / "a.json")
    gen.generate(exercises=second, data=tmp_path / "b.json")
    for p in SOLUTIONS:
        assert (first / p.name).read_bytes() == (second / p.name).read_bytes()
        assert (first / p.name).read_bytes() == (ROOT / "exercises" / p.name).read_bytes()
    assert (tmp_path / "a.json").read_bytes() == (tmp_path / "b.json").read_bytes()
    assert {p: (p.read_bytes(), p.stat().st_mtime_ns) for p in SOLUTIONS} == before
    with pytest.raises(GenerateError, match="must not be the solutions folder"):
        gen.generate(exercises=ROOT / "solutions", write=False)


def _answer_cells(nb):
    return {
        c.metadata["trajgen"]["question"]: c
        for c in nb.cells
        if "question" in c.metadata.get("trajgen", {})
    }


@pytest.mark.parametrize("path", SOLUTIONS, ids=lambda p: p.name)
def test_answers_become_tagged_stubs_with_the_question_and_a_hint(path):
    solution = nbformat.read(path, as_version=4)
    exercise = nbformat.read(ROOT / "exercises" / path.name, as_version=4)
    assert [c.id for c in exercise.cells] == [c.id for c in solution.cells]
    sol, ex = _answer_cells(solution), _answer_cells(exercise)
    assert set(sol) == {
        q.qid for q in EXERCISES[solution.metadata["trajgen"]["exercise"]].questions
    }
    for qid, cell in ex.items():
        assert "raises-exception" in cell.metadata["tags"]
        assert f'"Question {qid}: ' in cell.source and "raise NotImplementedError(" in cell.source
        assert "### BEGIN SOLUTION" not in cell.source and "### HINT" not in cell.source
        block = sol[qid].source.split("### BEGIN SOLUTION")[1].split("### END SOLUTION")[0]
        code = [
            ln.strip()
            for ln in block.splitlines()  # solution lines with content
            if any(ch.isalnum() for ch in ln) and not ln.strip().startswith("#")
        ]
        assert code and not [ln for ln in code if ln in cell.source.splitlines()]
        assert max(len(ln) for ln in cell.source.splitlines()) <= 100
    for cell in exercise.cells:
        if cell.cell_type == "code":
            assert cell.outputs == [] and cell.execution_count is None
    assert exercise.metadata["trajgen"]["generated_from"] == f"solutions/{path.name}"


def test_a_top_level_stub_sets_the_answers_to_none_and_then_raises():
    nb = nbformat.read(ROOT / "exercises" / "ex2_flatness.ipynb", as_version=4)
    ns = {}
    with pytest.raises(NotImplementedError, match=r"^Question 2\.2: the boundary velocities"):
        exec(_answer_cells(nb)["2.2"].source, ns)
    assert {
        k: ns[k] for k in ("ax_hw", "ay_hw", "V_mid", "theta_mid", "omega_mid")
    } == dict.fromkeys(("ax_hw", "ay_hw", "V_mid", "theta_mid", "omega_mid"))
    assert "T" not in ns  # only the answers are stubbed, not the solution's other names


def test_a_function_stub_defines_the_function_which_raises_the_hint():
    nb = nbformat.read(ROOT / "exercises" / "ex1_cubic.ipynb", as_version=4)
    ns = {}
    exec(_answer_cells(nb)["1.2"].source, ns)  # defining it does not raise
    with pytest.raises(NotImplementedError, match=r"Question 1\.2: build the 4 x 4 matrix M"):
        ns["cubic_coeffs"](0, 1, 4, 0, 2)
    assert ns["cubic_coeffs"].__doc__.startswith("Cubic through position and velocity")


@pytest.mark.parametrize(
    ("source", "message"),
    [
        ("x = 1\n### BEGIN SOLUTION\n### HINT: h\nx = 2\n", "without `### END SOLUTION`"),
        ("### BEGIN SOLUTION\nx = 2\n### END SOLUTION\n", "has no `### HINT: ...` line"),
        ("### END SOLUTION\n", "without `### BEGIN SOLUTION`"),
        ("x = 1\n", "has no `### BEGIN SOLUTION` block"),
        ("### BEGIN SOLUTION\n### HINT: h\ny = 2\n### END SOLUTION\n", "does not assign `x`"),
    ],
)
def test_malformed_solution_blocks_are_refused_with_their_place(source, message):
    with pytest.raises(GenerateError, match=f"^here: .*{message}"):
        stub_source(source, "9.9", "here", names=("x",))


def test_a_solution_cell_importing_trajgen_is_refused():
    nb = nbformat.read(SOLUTIONS[0], as_version=4)
    nb.cells.append(nbformat.v4.new_code_cell("from trajgen import cubic_coeffs"))
    with pytest.raises(GenerateError, match="must not import trajgen"):
        exercise_notebook(nb, SOLUTIONS[0].name)
    assert imports_trajgen("import trajgen.polynomial as p")
    assert imports_trajgen("%matplotlib inline\nimport numpy, trajgen")
    assert not imports_trajgen("from autograder.check import check")


def test_a_question_without_its_self_check_is_refused():
    nb = nbformat.read(SOLUTIONS[0], as_version=4)
    nb.cells = [c for c in nb.cells if c.metadata.get("trajgen", {}).get("self_check") != "1.3"]
    with pytest.raises(
        GenerateError, match=r"questions \['1.3'\] lack or do not match a self-check"
    ):
        exercise_notebook(nb, SOLUTIONS[0].name)


def _stored(got, want) -> bool:
    """A stored value is the reference's to 12 digits; entries below 1e-12 of the largest are
    stored as 0 (rounding residue)."""
    residue = 1e-12 * float(np.max(np.abs(want))) if np.size(want) else 0.0
    return bool(np.allclose(decode(got), want, rtol=1e-11, atol=max(residue, 1e-300)))


def test_public_cases_data_matches_the_reference():
    data = json.loads((ROOT / "autograder" / "data" / "public_cases.json").read_text())["questions"]
    assert set(data) == {q.qid for ex in EXERCISES.values() for q in ex.questions}
    n = 0
    for ex in EXERCISES.values():
        for q in ex.questions:
            d = data[q.qid]
            if q.kind == "function":
                assert [c["args"] for c in d["cases"]] == [list(c.args) for c in q.public]
                for case, stored in zip(q.public, d["cases"]):
                    for want, got in zip(q.expected(case), stored["expected"]):
                        assert _stored(got, want), (q.qid, case.label, decode(got), want)
                        n += 1
                for case, stored in zip(q.public, d["cases"]):
                    wrongs = q.wrongs(case)
                    for key, versions in stored["mistakes"].items():
                        for got in versions:  # each stored version is one the reference gives
                            assert any(
                                all(_stored(g, w) for g, w in zip(got, want))
                                for want in wrongs[key]
                            ), (q.qid, case.label, key)
            else:
                # The by-hand answers depend on the student's numbers: none are stored.
                assert [set(it) for it in d["items"]] == [
                    {"name", "description", "tol", "elementwise", "labels"} for _ in q.items
                ]
    assert n > 30
    # The lesson's own numbers, as stored for the self-check.
    np.testing.assert_allclose(decode(data["1.2"]["cases"][0]["expected"][0]), [0, 1, 2, -0.75])
    np.testing.assert_allclose(
        decode(data["1.3"]["cases"][0]["expected"][0]), [0, 0, 0, 10, -15, 6]
    )
    # A named mistake stored for the self-check: arctan puts "moving left" in the wrong half.
    left = data["2.1"]["cases"][2]
    assert left["label"] == "moving left and down"
    assert round(decode(left["mistakes"]["atan"][0][0]), 6) == 0.463648
