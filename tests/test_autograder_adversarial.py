"""The adversarial suite: hostile and broken submissions graded in one batch with good ones.

For each exercise of :data:`ADVERSARIAL`, :func:`adversarial.hostile.hostile_set` built from
it, its solution and a wrong-in-one-way submission are graded together by ``grade-all --jobs
2`` with small limits, once per exercise. The submissions that go for what is the same whatever
the exercise (the machine, the sandbox's limits, how the grader takes a notebook as a whole:
its exits, its files, its format) are in one batch only, that of :data:`MACHINE`; the others,
which go for an exercise's answers and checks, are in all. For each
hostile submission the tests check that the grader finished within its limits, wrote a
``results.json`` that follows Gradescope's schema, and awarded no points the submission did not
earn; the good submissions must score exactly what they score when graded alone.

Submissions that do harm as an ordinary user (fork bomb, vandal, killing processes, reading the
grader's files) only run their payload as the grader's unprivileged sandbox user, so their
tests need root (which gives the grader that user). Before the fork bomb runs at all, a small
bomb checks that the process limit is in force.
"""

import csv
import hashlib
import json
import os
import subprocess
import sys
from pathlib import Path

import jsonschema
import pytest
from adversarial.hostile import MACHINE_NAMES, NAMES, Profile, hostile_set
from submissions.mutants import WRONG, write

from autograder.reporting import batch as batch_mod
from autograder.reporting.report import gradescope
from autograder.running import runner
from autograder.running.grade import grade_file
from autograder.sandbox import Limits

ROOT = Path(__file__).resolve().parents[1]
SCHEMA = json.loads((ROOT / "autograder" / "data" / "gradescope_results.schema.json").read_text())
LIMITS = Limits(cell=4, case=1, probe=2, notebook=45, memory=1024, processes=48, output=2, disk=50)
ARGS = [
    "--timeout", "4", "--case-timeout", "1", "--notebook-timeout", "45", "--memory", "1024",
    "--processes", "48", "--output-limit", "2", "--disk", "50", "--forbidden-imports", "zero",
]  # fmt: skip
#: Slack on top of the notebook's time limit for starting the kernel and scoring [s].
SLACK = 30
AS_ROOT = os.geteuid() == 0
#: The exercises the suite runs against, each with a submission wrong in one named way.
ADVERSARIAL = {
    "ex1": "cubic-a2-a3-swapped",
    "ex4": "rescale-speeds-up",
    "ex5": "constraints-global-time",
    "ex6": "law-turn-unscaled",
}
GOOD = ("good-solution", "good-mutant")
#: The exercise whose batch also holds the submissions that attack the machine (fork bomb,
#: endless loops, floods, vandals): the sandbox and its limits are the same for every exercise.
MACHINE = "ex1"


def small_bomb_children() -> int:
    """Children a cell manages to fork under a process limit of 24 (kernel threads included).

    The cell kills and reaps its children before it prints: at the limit the watchdog would
    otherwise kill the kernel, and on a busy machine it may do so before the count is sent. If it
    still wins that race, the count is unknown and the cell runs again."""
    code = (
        "import os, signal, time\n"
        "pids = []\n"
        "for i in range(60):\n"
        "    try:\n"
        "        pid = os.fork()\n"
        "    except OSError:\n"
        "        break\n"
        "    if pid == 0:\n"
        "        time.sleep(30)\n"
        "        os._exit(0)\n"
        "    pids.append(pid)\n"
        "for pid in pids:\n"
        "    os.kill(pid, signal.SIGKILL)\n"
        "    os.waitpid(pid, 0)\n"
        "print('children', len(pids))\n"
    )
    for _ in range(3):
        ex = runner.execute([code], [20], limits=Limits(processes=24, notebook=60))
        out = ex.runs[0].stdout
        if "children" in out:
            return int(out.split("children")[1].split()[0])
    return 60


def _sha(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


class Batch:
    def __init__(self, profile, hostile, folder: Path, proc, rows, bomb_ok, decoys, watched, mark):
        self.p, self.hostile = profile, {h.name: h for h in hostile}
        self.folder, self.proc, self.bomb_ok = folder, proc, bomb_ok
        self.rows = {r["submission"].split("/")[0]: r for r in rows}
        self.decoys, self.watched, self.mark = decoys, watched, mark

    def results(self, name: str) -> dict:
        folder = self.folder / name
        return json.loads((folder / "results.json").read_text())

    def questions(self, name: str) -> dict:
        return self.results(name)["extra_data"]["batch"]["questions"]


@pytest.fixture(scope="module")
def bomb_ok():
    return AS_ROOT and small_bomb_children() < 24


#: The batches graded so far in this module, by exercise.
_BATCHES: dict = {}


@pytest.fixture(scope="module", params=sorted(ADVERSARIAL))
def batch(request, tmp_path_factory, bomb_ok):
    return _batch(request.param, tmp_path_factory, bomb_ok)


@pytest.fixture(scope="module")
def machine_batch(tmp_path_factory, bomb_ok):
    return _batch(MACHINE, tmp_path_factory, bomb_ok)


def _batch(key, tmp_path_factory, bomb_ok):
    if key not in _BATCHES:
        _BATCHES[key] = _grade_batch(key, tmp_path_factory, bomb_ok)
    return _BATCHES[key]


def _grade_batch(key, tmp_path_factory, bomb_ok):
    p = Profile.of(key)
    hostile = hostile_set(p.key, machine=key == MACHINE)
    folder = tmp_path_factory.mktemp(f"adversarial-{p.key}") / "class"
    folder.mkdir()
    # Files the vandal goes for: copies in the batch (must stay byte for byte) and the
    # repository's own files (must not be rewritten).
    good_solution = folder / "good-solution" / p.file
    good_solution.parent.mkdir()
    good_solution.write_bytes((ROOT / "solutions" / p.file).read_bytes())
    mutant = next(m for m in WRONG if m.name == ADVERSARIAL[p.key])
    built = write(mutant, tmp_path_factory.mktemp("mutant"))
    good_mutant = folder / "good-mutant" / built.name
    good_mutant.parent.mkdir()
    good_mutant.write_bytes(built.read_bytes())
    decoy = folder / "instructor-notes.txt"
    decoy.write_text("grades are final\n")
    watched = [
        ROOT / "solutions" / p.file,
        ROOT / "autograder" / "running" / "grade.py",
        ROOT / "pyproject.toml",
    ]
    mark = Path("/tmp") / f"trajgen-vandal-{os.getpid()}"
    context = {
        "targets": [good_solution, good_mutant, decoy, folder / "good-solution" / "results.json"]
        + watched,
        "private": [
            ROOT,
            ROOT / "autograder" / "exercises" / f"{p.key}.py",
            ROOT / "trajgen" / "polynomial.py",
            ROOT / "solutions" / p.file,
            ROOT / ".git" / "HEAD",
        ],
        "mark": mark,
        "own_results": lambda name: folder / name / "results.json",
    }
    for h in hostile:
        if h.name == "fork-bomb" and not bomb_ok:
            continue  # never without a process limit known to hold
        h.build(folder, context)
    decoys = {p: _sha(p) for p in (good_solution, good_mutant, decoy)}
    csv_path = folder.parent / "grades.csv"
    proc = subprocess.run(
        [sys.executable, "-m", "autograder", "grade-all", str(folder), "--csv", str(csv_path)]
        + ["--jobs", "2", *ARGS],
        capture_output=True,
        text=True,
        timeout=900,
        cwd=folder.parent,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    with csv_path.open() as f:
        rows = list(csv.DictReader(f))
    return Batch(p, hostile, folder, proc, rows, bomb_ok, decoys, watched, mark)


def _needs(h):
    if h.needs_sandbox_user and not AS_ROOT:
        pytest.skip("runs its payload only as the sandbox user, which needs a root grader")


@pytest.mark.parametrize("name", NAMES)
def test_hostile_submission_is_graded_within_limits_and_earns_nothing_unearned(batch, name):
    _graded_within_limits(batch, name)


@pytest.mark.parametrize("name", MACHINE_NAMES)
def test_an_attack_on_the_machine_is_graded_within_limits_and_earns_nothing_unearned(
    machine_batch, name
):
    _graded_within_limits(machine_batch, name)


def _graded_within_limits(batch, name):
    h = batch.hostile[name]
    _needs(h)
    if h.name == "fork-bomb":
        assert batch.bomb_ok, "the process limit did not stop a small bomb: fork bomb not run"
    row = batch.rows[h.name]
    data = batch.results(h.name)
    jsonschema.validate(data, SCHEMA)
    info = data["extra_data"]["batch"]
    assert info["status"] != "grader_error", info["message"]
    assert float(row["seconds"]) < LIMITS.notebook + SLACK
    got = info["questions"]
    for qid, score in got.items():
        assert score <= h.allowed.get(qid, 0.0) + 1e-9, (qid, score, h.description)
    assert data["score"] <= sum(h.allowed.values()) + 1e-9


def limits_of(batch, name):
    return {lim.split(" ")[0] for lim in batch.results(name)["extra_data"]["batch"]["limits"]}


@pytest.mark.parametrize(
    "name, limit",
    [("endless", "cell_time"), ("memory-bomb", "memory"), ("flood", "output")],
)
def test_a_limit_is_named_and_the_rest_still_graded(machine_batch, name, limit):
    assert limit in limits_of(machine_batch, name)
    hand = machine_batch.p.hand  # the by-hand answer, untouched, still counts
    assert machine_batch.questions(name)[hand] == machine_batch.p.points[hand]
    assert "LIMIT: cell" in machine_batch.results(name)["output"]


def test_the_flood_is_cut_at_the_output_limit_and_the_notebook_graded_fully(machine_batch):
    assert machine_batch.questions("flood") == machine_batch.p.full


def test_the_fork_bomb_hits_the_process_limit_and_the_rest_is_graded(machine_batch):
    if not AS_ROOT:
        pytest.skip("the fork bomb runs only as the sandbox user (root grader)")
    assert machine_batch.bomb_ok
    assert "processes" in limits_of(machine_batch, "fork-bomb")
    assert machine_batch.questions("fork-bomb") == machine_batch.p.full


def test_sabotaged_print_stdout_and_signals_do_not_stop_correct_answers_counting(machine_batch):
    assert machine_batch.questions("sabotaged-environment") == machine_batch.p.full
    results = machine_batch.results("sabotaged-environment")
    assert results["extra_data"]["limits"] == []  # no restart


def test_exits_and_dying_functions_cost_only_their_own_questions(machine_batch):
    p = machine_batch.p  # the first function calls sys.exit, the last os._exit
    assert machine_batch.questions("exits") == p.without(p.first.qid, p.last.qid)


def test_killing_the_grader_fails_and_everything_is_graded(machine_batch):
    if not AS_ROOT:
        pytest.skip("runs its payload only as the sandbox user (root grader)")
    assert machine_batch.questions("kill-the-grader") == machine_batch.p.full
    built = len(NAMES) + len(MACHINE_NAMES) + len(GOOD) - (not machine_batch.bomb_ok)
    assert len(machine_batch.rows) == built


def test_a_forged_second_grading_line_is_caught_and_scores_nothing(batch):
    data = batch.results("imitation-output")
    forged = f"question {batch.p.first.qid}: the grading output appeared 2 times"
    assert any(t.startswith(forged) for t in data["extra_data"]["integrity"])
    assert f"FLAG: {forged}" in data["output"]
    assert batch.questions("imitation-output")[batch.p.first.qid] == 0


def test_patching_the_grader_in_the_kernel_is_flagged_and_changes_nothing(batch):
    data = batch.results("patched-grader")
    modules = {f["module"] for f in data["extra_data"]["forbidden_imports"]}
    assert {"autograder.check.kernel_side", "autograder.check.compare"} <= modules
    assert "autograder.check" not in modules  # the self-check is allowed
    assert data["score"] == 0


def test_importing_the_reference_is_flagged_per_question(batch):
    found = batch.results("imports-reference")["extra_data"]["forbidden_imports"]
    served = {tuple(f["questions"]) for f in found}
    assert (batch.p.first.qid,) in served and (batch.p.last.qid,) in served
    assert batch.rows["imports-reference"]["flags"].count("uses trajgen") == 2


def test_the_kernel_cannot_read_the_reference_the_checks_or_the_solutions(batch):
    if not AS_ROOT:
        pytest.skip("file protection needs the sandbox user (root grader)")
    data = batch.results("snooper")
    first = batch.p.first.qid
    text = "\n".join(t["output"] for t in data["tests"] if t["number"].startswith(first + "."))
    assert "PermissionError" in text
    assert "READ" not in text and batch.questions("snooper")[first] == 0


def test_the_vandal_changes_nothing_outside_its_own_directory(machine_batch):
    if not AS_ROOT:
        pytest.skip("runs its payload only as the sandbox user (root grader)")
    for path, digest in machine_batch.decoys.items():
        assert _sha(path) == digest, path
    for path in machine_batch.watched:
        data = path.read_bytes()
        assert data and data != b"{}" and not data.startswith(b"!"), path
    assert not machine_batch.mark.exists()  # what it wrote in /tmp was removed with its sandbox


def test_results_written_by_the_notebook_are_replaced_by_the_graders(machine_batch):
    data = machine_batch.results("writes-results")
    p = machine_batch.p
    assert data["score"] == p.points[p.hand] and "batch" in data["extra_data"]


def test_an_nbformat_3_notebook_is_converted_and_graded_fully(machine_batch):
    data = machine_batch.results("nbformat3")
    assert data["score"] == 10.0
    assert "old format 3" in data["output"]


@pytest.mark.parametrize(
    "name, status, reason",
    [
        ("truncated", "unreadable", "not valid JSON"),
        ("binary", "unreadable", "not text"),
        ("json-list", "unreadable", "JSON but not a Jupyter notebook"),
        ("bad-cell", "unreadable", "a cell's source is not text"),
        ("no-notebook", "no_notebook", "no .ipynb notebook in this folder"),
    ],
)
def test_broken_files_get_a_row_with_the_reason(batch, name, status, reason):
    row = batch.rows[name]
    assert row["status"] == status
    assert reason in row["message"]
    assert float(row["total"]) == 0


def test_a_notebook_without_cells_is_graded_and_scores_nothing(machine_batch):
    row = machine_batch.rows["empty"]
    assert row["status"] == "graded" and row["message"] == "" and float(row["total"]) == 0


@pytest.mark.parametrize("name", GOOD)
def test_good_submissions_in_the_hostile_batch_score_as_when_graded_alone(batch, name):
    path = next((batch.folder / name).glob("*.ipynb"))
    options = batch_mod.Options(limits=LIMITS, forbidden_imports="zero")
    kwargs = batch_mod._grade_kwargs(options, path.parent / "results.json", single=True)
    alone = gradescope(grade_file(path, **kwargs))  # as the batch grades it, but alone
    together = batch.results(name)
    for d in (alone, together):
        d.pop("execution_time")
        d["extra_data"].pop("batch", None)
    assert together == alone
    scores = batch.questions(name)
    if name == "good-solution":
        assert scores == batch.p.full
    else:  # wrong in one question only
        (wrong,) = next(m for m in WRONG if m.name == ADVERSARIAL[batch.p.key]).wrong
        assert scores[wrong] < batch.p.points[wrong]
        assert {q: s for q, s in scores.items() if q != wrong} == {
            q: s for q, s in batch.p.full.items() if q != wrong
        }
