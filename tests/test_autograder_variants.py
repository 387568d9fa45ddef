"""Exercises that cannot be copied: numbers per STUDENT_ID, the same in the self-check and the
grader, and answers fitting someone else's numbers graded wrong and flagged."""

import io
import json
import math
from contextlib import redirect_stdout
from fractions import Fraction
from pathlib import Path

import nbformat
import numpy as np
import pytest
from submissions.mutants import FILES, set_student_id

from autograder.authoring.spec import Case, Exercise
from autograder.check import check, evaluate, variants, your_numbers
from autograder.check.misconceptions import close
from autograder.cli import main
from autograder.exercises import CATALOGUE, EXERCISES, ex1, ex2, ex3, ex6
from autograder.reporting.report import gradescope, terminal
from autograder.running import students
from autograder.running.grade import grade_file

ROOT = Path(__file__).resolve().parents[1]
KEYS = [k for k, ex in EXERCISES.items() if ex.numbers is not None]
IDS = [f"s{1000 + i}" for i in range(60)]


def _value_question(ex):
    (q,) = EXERCISES[ex].value_questions
    return q


def _answers(qid, n):
    return EXERCISES["ex" + qid[0]].question(qid).right(n)


@pytest.mark.parametrize("ex", KEYS)
def test_the_same_id_gives_the_same_numbers_and_two_ids_different_ones(ex):
    assert variants.numbers(ex, "alice") == variants.numbers(ex, "alice")
    assert variants.numbers(ex, "alice") != variants.numbers(ex, "bob")
    assert variants.numbers(ex, "  Alice ") == variants.numbers(ex, "alice")  # as typed
    drawn = {json.dumps(variants.numbers(ex, f"student {i}"), sort_keys=True) for i in range(300)}
    assert len(drawn) >= 250  # the pools are large: few pairs of students share numbers


def test_no_id_gives_the_lessons_numbers_and_answers():
    assert variants.numbers("ex1", "") == {
        "x0": 1.0,
        "xdot0": -1.0,
        "xf": 5.0,
        "xdotf": 3.0,
        "T": 2.0,
    }
    a = _answers("1.1", variants.numbers("ex1", ""))["a_hand"]
    np.testing.assert_allclose(a, [1, -1, 2.5, -0.5])
    n2 = variants.numbers("ex2", "")
    assert (n2["start"], n2["goal"], n2["T"], n2["t_mid"]) == (
        [0.0, 0.0, -math.pi / 2, 0.5],
        [5.0, 5.0, -math.pi / 2, 0.5],
        15.0,
        7.5,
    )
    v = _answers("2.2", n2)
    assert (round(v["V_mid"], 6), round(v["theta_mid"], 6), round(v["omega_mid"], 6)) == (
        0.901388,
        0.982794,
        0,
    )
    k = _answers("3.3", variants.numbers("ex3", ""))
    assert round(k["k_hw"], 6) == 1.802776 and round(k["T_new"], 2) == 27.04
    assert round(k["V_peak_new"], 6) == 0.5  # the speed limit binds


def test_the_by_hand_numbers_keep_the_arithmetic_friendly():
    for sid in IDS:
        n = variants.numbers("ex1", sid)
        exact = ex1.exact(n)
        assert all(c.denominator in (1, 2, 4, 8) and abs(c) <= 6 for c in exact), (sid, exact)
        assert all(Fraction(v) == int(v) for v in n.values())  # integer conditions and T
        assert n["T"] != 1 and exact[3] != 0
        n2 = variants.numbers("ex2", sid)
        for theta in (n2["start"][2], n2["goal"][2]):  # V cos(theta), V sin(theta) exact
            assert round(theta / (math.pi / 2), 12) in (-1, 0, 1, 2)
        assert ex2.min_speed(n2) >= 0.2  # well away from the flatness singularity


def test_both_limits_bind_for_some_students():
    binding = set()
    for sid in IDS:
        n = variants.numbers("ex3", sid)
        p = ex3.peaks(n)
        kv, kw = p["V"] / n["V_max"], p["omega"] / n["omega_max"]
        assert min(kv, kw) > 1.04 and abs(kv / kw - 1) > 0.04  # both broken, one clearly worse
        binding.add("turn rate" if kw > kv else "speed")
    assert binding == {"speed", "turn rate"}


@pytest.mark.parametrize("ex", KEYS)
def test_the_self_checks_own_answers_agree_with_the_reference(ex):
    """The exercise's numpy computation (which the self-check runs in the student's kernel)
    against the reference (trajgen, in the grader), for many students' numbers."""
    q = _value_question(ex)
    for sid in ["", *IDS[:25]]:
        n = variants.numbers(ex, sid)
        mine, theirs = q.right(n), q.reference(n)
        for item in q.items:
            assert close(mine[item.name], theirs[item.name], item.tol), (sid, item.name)


def _as_function_case(ex, n):
    """The by-hand numbers as the arguments of the function question computing the same, and
    which of its outputs are which answers."""
    if ex == "ex1":
        args = (n["x0"], n["xdot0"], n["xf"], n["xdotf"], n["T"])
        return "1.2", args, {"a_hand": lambda r: r}
    if ex == "ex4":
        args = (np.array(n["V"]), np.array(n["omega"]), n["V_max"], n["omega_max"])
        return "4.3", args, {"V_tilde": lambda r: r[0], "omega_tilde": lambda r: r[1]}
    if ex == "ex5":
        args = (n["T"], n["r"], n["k"] + 1)
        return "5.2", args, {"Q_jk": lambda r: r[n["j"], n["k"]]}
    if ex == "ex6":
        args = (np.array(n["reference"]), np.array(n["pose"]), ex6.GAINS)
        return "6.2", args, {"commands": lambda r: np.array(r, dtype=float)}
    args = (n["start"], n["goal"], n["T"], np.array([n["t_mid"]]))
    parts = {"theta_mid": 2, "V_mid": 3, "omega_mid": 4}
    return "2.3", args, {name: (lambda r, i=i: r[i][0]) for name, i in parts.items()}


@pytest.mark.parametrize("ex", ["ex1", "ex2", "ex4", "ex5", "ex6"])
def test_a_by_hand_mistake_gives_what_the_same_mistake_gives_in_the_function_question(ex):
    """Each mistake is defined once: made in the numpy computation of the by-hand answers, it
    gives what it gives in the function question computed from the reference."""
    q = _value_question(ex)
    compared = set()
    for sid in ["", *IDS[:10]]:
        n = variants.numbers(ex, sid)
        qid, args, outputs = _as_function_case(ex, n)
        fq = EXERCISES[ex].question(qid)
        # Without a mistake, too: the by-hand computation is the function's.
        expected = fq.expected(_case(args))
        result = expected[0] if len(fq.outputs) == 1 else expected  # as the function returns it
        for name, part in outputs.items():
            item = next(it for it in q.items if it.name == name)
            assert close(q.right(n)[name], part(result), item.tol), sid
        for m in [m for m in q.mistakes if m in fq.mistakes]:
            for mine, theirs in zip(q.answers(n, m), fq.wrong(m, *args)):
                for name, part in outputs.items():
                    item = next(it for it in q.items if it.name == name)
                    assert close(mine[name], part(theirs), item.tol), (sid, m.key, name)
            compared.add(m.key)
    shared = {m.key for m in q.mistakes if m in EXERCISES[ex].question(qid).mistakes}
    assert compared == shared and len(shared) >= 2


def _case(args):
    """A case with these arguments (arrays passed as arrays)."""
    plain = tuple(a.tolist() if isinstance(a, np.ndarray) else a for a in args)
    arrays = tuple(i for i, a in enumerate(args) if isinstance(a, np.ndarray))
    return Case("by hand", plain, arrays)


@pytest.mark.parametrize("ex", KEYS)
def test_every_students_numbers_tell_the_named_mistakes_apart(ex):
    q = _value_question(ex)
    for sid in IDS[:25]:
        n = variants.numbers(ex, sid)
        right = q.right(n)
        tols = {it.name: it.tol for it in q.items}
        for key, versions in q.mistaken(n).items():
            differs = [any(not close(v[k], right[k], tols[k]) for k in right) for v in versions]
            assert all(differs) or CATALOGUE[key].may_coincide, (sid, key)


def test_an_exercise_without_by_hand_questions_declares_no_numbers_and_is_graded_with_none():
    only_functions = Exercise(
        "exF", "functions only", "exF_f.ipynb", EXERCISES["ex3"].questions[:2]
    )
    ctx = students.context(only_functions, [(2, 'STUDENT_ID = "alice"')])
    assert (ctx.student_id, ctx.numbers) == ("alice", {})
    with pytest.raises(ValueError, match="`exercise` must be one of"):
        variants.numbers("exF", "alice")


# --- Which identifier a notebook carries -----------------------------------------------------


def test_the_id_is_read_from_the_source_first_assignment_wins():
    r = students.read_student_id([(2, 'STUDENT_ID = "alice"'), (5, "x = 1")])
    assert (r.student_id, r.cell, r.others, r.problems) == ("alice", 2, [], [])
    r = students.read_student_id(
        [(2, '%matplotlib inline\nSTUDENT_ID = "alice"'), (7, 'STUDENT_ID = "bob"')]
    )
    assert r.student_id == "alice" and r.others == [(7, "bob")]
    assert r.problems == [
        "STUDENT_ID is set again in cell 7 (to 'bob'); grading uses 'alice' from cell 2"
    ]
    r = students.read_student_id([(2, "STUDENT_ID = input()")])
    assert r.student_id == "" and "is not a plain string" in r.problems[0]
    assert students.read_student_id([(2, "x = 1")]).student_id == ""
    same = students.read_student_id([(2, 'STUDENT_ID = "alice"'), (4, 'STUDENT_ID = "ALICE"')])
    assert same.problems == [] and same.others == []


def test_the_grading_context_checks_against_the_default_the_notebook_and_the_roster():
    cells = [(2, 'STUDENT_ID = "alice"'), (9, 'STUDENT_ID = "bob"')]
    ctx = students.context(EXERCISES["ex1"], cells, roster=["alice", "bob", "carol", "Carol "])
    assert ctx.numbers == variants.numbers("ex1", "alice")
    assert [o for _, o in ctx.others] == ["", "bob", "carol"]
    assert students.context(EXERCISES["ex1"], [(2, 'STUDENT_ID = ""')], ["alice"]).flags == [
        "the notebook has no STUDENT_ID, although this assignment has a roster: graded with "
        "the lesson's default numbers"
    ]
    assert students.context(EXERCISES["ex1"], [(2, 'STUDENT_ID = "zed"')], ["alice"]).flags == [
        "STUDENT_ID 'zed' is not on the roster"
    ]


# --- The notebooks ----------------------------------------------------------------------------


@pytest.mark.parametrize("ex", KEYS)
def test_the_exercise_notebook_starts_with_the_id_and_prints_the_students_numbers(ex):
    nb = nbformat.read(ROOT / "exercises" / FILES[ex], as_version=4)
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert code[0].source.splitlines()[-1] == 'STUDENT_ID = ""'
    assert f'numbers = your_numbers("{ex}", STUDENT_ID)' in code[1].source
    for sid in ("", "alice"):
        ns: dict = {}
        out = io.StringIO()
        with redirect_stdout(out):
            exec(code[0].source.replace('""', repr(sid)), ns)
            exec(code[1].source, ns)
        assert ns["numbers"] == variants.numbers(ex, sid)
        expected = io.StringIO()
        with redirect_stdout(expected):
            your_numbers(ex, sid)
        assert out.getvalue() == expected.getvalue()
        assert variants.describe(ex, ns["numbers"])[0] in out.getvalue()


def test_the_printed_numbers_are_the_ones_the_question_needs():
    out = io.StringIO()
    with redirect_stdout(out):
        n = your_numbers("ex1", "alice")
    line = out.getvalue().splitlines()[1]
    T = f"{n['T']:g}"
    assert line == (
        f"  question 1.1: x(0) = {n['x0']:g}, xdot(0) = {n['xdot0']:g}, x({T}) = {n['xf']:g}, "
        f"xdot({T}) = {n['xdotf']:g}, so T = {T} s"
    )


def test_the_self_check_uses_the_notebooks_student_id(capsys):
    alice = _answers("1.1", variants.numbers("ex1", "alice"))["a_hand"]
    lesson = [1.0, -1.0, 2.5, -0.5]
    ns = {"check": check, "alice": list(alice), "lesson": lesson, "STUDENT_ID": "alice"}
    exec("check('1.1', alice)", ns)
    assert capsys.readouterr().out.startswith("Question 1.1 (a_hand): all 4 answers are right.")
    exec("check('1.1', lesson)", ns)
    out = capsys.readouterr().out
    assert "answers are right." in out.splitlines()[0] and "all 4" not in out
    assert (
        "Note: a_hand fit the lesson's default numbers, not those of your STUDENT_ID 'alice'" in out
    )
    assert evaluate("1.1", lesson).status == "pass"  # without an id: the lesson's numbers


def test_public_cases_json_holds_no_by_hand_answers():
    data = json.loads((ROOT / "autograder" / "data" / "public_cases.json").read_text())
    for qid in [q.qid for ex in EXERCISES.values() for q in ex.value_questions]:
        for item in data["questions"][qid]["items"]:
            assert "expected" not in item
    text = json.dumps(data["questions"]["3.3"]) + json.dumps(data["questions"]["1.1"])
    assert "1.80277" not in text and "2.5" not in text


# --- Grading with identifiers (each grading runs a kernel) ------------------------------------


def _notebook(ex, tmp_path, student_id="", edit=None, name=None):
    nb = nbformat.read(ROOT / "solutions" / FILES[ex], as_version=4)
    if student_id:
        set_student_id(nb, student_id)
    if edit:
        edit(nb)
    path = tmp_path / (name or student_id or "none") / FILES[ex]
    path.parent.mkdir(parents=True, exist_ok=True)
    nbformat.write(nb, path)
    return path


@pytest.mark.parametrize("ex", KEYS)
def test_solutions_score_full_marks_for_a_students_own_numbers(ex, tmp_path):
    result = grade_file(_notebook(ex, tmp_path, "alice"))
    assert result.student_id == "alice" and result.numbers == variants.numbers(ex, "alice")
    assert result.numbers != variants.numbers(ex, "")
    assert result.score == pytest.approx(10) and result.flags == []
    assert "Student id: 'alice'" in terminal(result)


def _answer_cell(nb, qid):
    return next(c for c in nb.cells if c.metadata.get("trajgen", {}).get("question") == qid)


def test_by_hand_answers_for_the_lessons_numbers_are_wrong_for_a_student_and_flagged(tmp_path):
    def lesson_answers(nb):
        _answer_cell(nb, "1.1").source += "\na_hand = [1.0, -1.0, 2.5, -0.5]"

    result = grade_file(_notebook("ex1", tmp_path, "alice", lesson_answers))
    scores = {q.qid: q.score for q in result.questions}
    assert scores == {"1.1": 0, "1.2": 4, "1.3": 4}
    flag = (
        "1.1: the answers a_hand fit the lesson's default numbers (those of an empty STUDENT_ID), "
        "not those of STUDENT_ID 'alice': they are graded as wrong. Use the numbers the notebook "
        "prints for your STUDENT_ID."
    )
    assert result.flags == [flag]
    assert f"FLAG: {flag}" in terminal(result).splitlines()
    out = gradescope(result)
    assert f"FLAG: {flag}" in out["output"] and out["extra_data"]["flagged_ids"] == [""]
    # The same answers without an identifier are right: it is the lesson's own exercise.
    assert grade_file(_notebook("ex1", tmp_path, "", lesson_answers, "plain")).score == 10


def test_answers_for_another_roster_id_are_flagged_without_naming_it_to_the_student(
    tmp_path, capsys
):
    def bobs_numbers(nb):
        cell = next(c for c in nb.cells if "your_numbers(" in c.source)
        cell.source = cell.source.replace("STUDENT_ID)", '"bob")')

    nb = _notebook("ex3", tmp_path, "alice", bobs_numbers)
    roster = tmp_path / "roster.txt"
    roster.write_text("# class of 2026\nalice\nbob\ncarol\n")
    results = tmp_path / "out" / "results.json"
    assert main(["grade", str(nb), "--roster", str(roster), "--json", str(results)]) == 0
    report = capsys.readouterr().out
    assert (
        "FLAG: 3.3: the answers k_hw, T_new, V_peak_new, A_peak_new fit the numbers of "
        "another student on the roster, not those of STUDENT_ID 'alice'"
    ) in report
    data = json.loads(results.read_text())
    assert data["extra_data"]["flagged_ids"] == ["bob"]
    assert [t["score"] for t in data["tests"] if t["number"].startswith("3.3")] == [0]
    shown = data["output"] + "".join(t["output"] for t in data["tests"])
    assert "bob" not in shown


def test_an_id_changed_later_in_the_notebook_is_graded_with_the_first_and_flagged(tmp_path):
    def second_id(nb):
        i = next(k for k, c in enumerate(nb.cells) if "your_numbers(" in c.source)
        cell = nbformat.v4.new_code_cell('STUDENT_ID = "bob"')
        cell.id = "changed-id"
        nb.cells.insert(i, cell)

    result = grade_file(_notebook("ex2", tmp_path, "alice", second_id))
    assert result.student_id == "alice"
    assert {q.qid: q.score for q in result.questions}["2.2"] == 0
    assert result.flags[0] == (
        "STUDENT_ID is set again in cell 3 (to 'bob'); grading uses 'alice' from cell 2"
    )
    assert result.flags[1].startswith(
        "2.2: the answers ax_hw, ay_hw, V_mid, theta_mid, omega_mid fit the numbers of "
        "STUDENT_ID 'bob', set in cell 3, not those of STUDENT_ID 'alice'"
    )
