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
from autograder.check.misconceptions import close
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


def test_public_cases_data_matches_the_reference():
    data = json.loads((ROOT / "autograder" / "data" / "public_cases.json").read_text())["questions"]
    assert set(data) == {q.qid for ex in EXERCISES.values() for q in ex.questions}
    n = n_exact = 0
    for ex in EXERCISES.values():
        for q in ex.questions:
            d = data[q.qid]
            if q.kind == "function":
                assert [c["args"] for c in d["cases"]] == [list(c.args) for c in q.public]
                for case, stored in zip(q.public, d["cases"]):
                    scale = gen.case_scale(stored)
                    got = decode(stored["expected"])
                    # This machine's reference agrees within the rounding of the data, and so
                    # within the question's own tolerance (the self-check passes a correct answer).
                    for want, value, out in zip(q.expected(case), got, q.outputs):
                        assert gen.written_close(value, want, scale), (q.qid, case.label)
                        assert close(value, want, out.tol), (q.qid, case.label)
                        n += 1
                    if q.exact is not None:  # bit for bit the nearest doubles of the exact answer
                        for value, exact in zip(got, q.expected(case, exact=True)):
                            assert np.array_equal(value, exact), (q.qid, case.label)
                            n_exact += 1
                    wrongs = q.wrongs(case)
                    for key, versions in stored["mistakes"].items():
                        for version in versions:  # each stored version is one the reference gives
                            assert any(
                                all(
                                    gen.written_close(g, w, scale)
                                    for g, w in zip(decode(version), want)
                                )
                                for want in wrongs[key]
                            ), (q.qid, case.label, key)
            else:
                # The by-hand answers depend on the student's numbers: none are stored.
                assert [set(it) for it in d["items"]] == [
                    {"name", "description", "tol", "elementwise", "labels"} for _ in q.items
                ]
    assert n > 30 and n_exact >= 14
    # The lesson's own numbers, as stored for the self-check: exact where they are rational.
    assert decode(data["1.2"]["cases"][0]["expected"][0]).tolist() == [0, 1, 2, -0.75]
    assert decode(data["1.2"]["cases"][1]["expected"][0]).tolist() == [0, 0, 1 / 15, -2 / 675]
    assert decode(data["1.3"]["cases"][0]["expected"][0]).tolist() == [0, 0, 0, 10, -15, 6]
    # A named mistake stored for the self-check: arctan puts "moving left" in the wrong half.
    left = data["2.1"]["cases"][2]
    assert left["label"] == "moving left and down"
    assert round(decode(left["mistakes"]["atan"][0][0]), 6) == 0.463648


def _numbers(value):
    """Every number in a stored value, however its lists nest (a yes/no answer counts as 0 or 1)."""
    if isinstance(value, list | tuple):
        for v in value:
            yield from _numbers(v)
    else:
        yield from np.ravel(np.asarray(value, dtype=float))


def test_no_stored_value_is_floating_point_residue():
    """A value that is 0 in exact arithmetic is stored as 0, not as what one machine's rounding
    left (1.4e-17 here, 0.0 there): every nonzero stored value is far above the case's scale
    times the float epsilon."""
    data = json.loads(gen.DATA.read_text())["questions"]
    cases = [c for d in data.values() for c in d.get("cases", [])]
    for case in cases:
        scale = gen.case_scale(case)
        values = np.array(list(_numbers(decode([*case["expected"], *case["mistakes"].values()]))))
        tiny = values[(values != 0) & (np.abs(values) < gen.ZERO * scale)]
        assert not tiny.size, (case["label"], tiny)
    assert len(cases) > 15


def _data_with(change) -> str:
    data = json.loads(gen.DATA.read_text())
    change(data["questions"])
    return json.dumps(data)


def _first_coefficients(questions):
    return questions["1.2"]["cases"][1]["expected"][0]["__ndarray__"]


def test_the_drift_check_allows_the_last_rounded_digit_and_nothing_more():
    new = gen.DATA.read_text()

    def nudge(relative=0.0, absolute=0.0, index=2):
        def change(questions):
            values = _first_coefficients(questions)  # [0, 0, 1/15, -2/675]
            values[index] = values[index] * (1 + relative) + absolute

        return _data_with(change)

    assert gen.same_data(new, new)
    # Another machine's rounding: one unit in the 12th digit, or residue where this one wrote 0.
    assert gen.same_data(nudge(relative=3e-12), new)
    assert gen.same_data(nudge(absolute=1.4e-17, index=1), new)
    assert gen.same_data(nudge(absolute=-1.2e-15, index=0), new)
    # Real changes.
    assert not gen.same_data(nudge(relative=1e-9), new)
    assert not gen.same_data(nudge(absolute=1e-9, index=1), new)

    def relabel(questions):
        questions["1.2"]["cases"][1]["label"] += " (edited)"

    def drop_mistake(questions):
        questions["1.2"]["cases"][1]["mistakes"].popitem()

    def retype(questions):
        questions["1.2"]["points"] = "4"

    for change in (relabel, drop_mistake, retype):
        assert not gen.same_data(_data_with(change), new), change.__name__
    assert not gen.same_data(None, new) and not gen.same_data("not json", new)


def test_generate_leaves_data_alone_that_differs_only_in_rounding(tmp_path):
    data = tmp_path / "public_cases.json"
    other_machine = _data_with(
        lambda questions: _first_coefficients(questions).__setitem__(1, 1.38777878078e-17)
    )
    data.write_text(other_machine)
    written = {w.path.name: w.changed for w in gen.generate(exercises=tmp_path, data=data)}
    assert written["public_cases.json"] is False and data.read_text() == other_machine


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_data_does_not_depend_on_the_rounding_of_linear_algebra(monkeypatch, seed):
    """Another CPU or BLAS build, imitated: every solve, inverse and least-squares result moves
    by a few units of rounding, as much as cancellation leaves in its largest entry, so that an
    exact 0 comes out as a residue of either sign (and a residue as 0). The data written must
    still be what is committed, up to its rounding: no stored value may be a quotient of
    residues."""
    import scipy.linalg  # trajgen.splines imports its banded solver from here when it solves

    rng = np.random.default_rng(seed)

    def nudged(x):
        ulps = rng.integers(-2, 3, size=np.shape(x)) * np.finfo(float).eps
        return x + ulps * np.abs(x).max(initial=0.0)

    def another_cpus(f, first_only=False):
        def run(*args, **kwargs):
            out = f(*args, **kwargs)
            return (nudged(out[0]), *out[1:]) if first_only else nudged(out)

        return run

    for module, name in (
        (np.linalg, "solve"),
        (np.linalg, "inv"),
        (scipy.linalg, "solveh_banded"),
    ):
        monkeypatch.setattr(module, name, another_cpus(getattr(module, name)))
    monkeypatch.setattr(np.linalg, "lstsq", another_cpus(np.linalg.lstsq, first_only=True))
    assert gen.same_data(gen.DATA.read_text(), gen.render_data())
