"""The sandbox around the student's kernel, and the one channel results come back through.

Kernel-free tests cover the kernel-side encoder and JSON writer, the grader-side check of what
comes back, and the bounded output capture. Kernel tests each run a few cells in a sandboxed
kernel with small limits (a second or two each). Tests of the unprivileged user need a root
grader and are skipped otherwise.
"""

import importlib.machinery
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from autograder import sandbox
from autograder.check import kernel_side
from autograder.running import runner
from autograder.running.channel import Channel, check_payload, check_value
from autograder.sandbox import Limits
from autograder.sandbox import kernel as kernel_mod
from autograder.sandbox import watchdog as watchdog_mod

ROOT = Path(__file__).resolve().parents[1]
AS_ROOT = os.geteuid() == 0
needs_root = pytest.mark.skipif(not AS_ROOT, reason="the unprivileged user needs a root grader")


# --- What crosses: exact JSON values ----------------------------------------------------------


class LyingFloat(float):
    def __float__(self):
        return 99.0

    def __eq__(self, other):
        return True

    __hash__ = float.__hash__


class LyingList(list):
    def __iter__(self):
        return iter([42.0])

    def __len__(self):
        return 1

    def __eq__(self, other):
        return True


class LyingStr(str):
    def __str__(self):
        return "forged"


class FakeFloat:
    """Claims to be a float to isinstance()."""

    __class__ = property(lambda self: float)

    def __repr__(self):
        return "FakeFloat()"


class Matrix(np.ndarray):
    def tolist(self):
        return [1.0, 2.0, 3.0]


def roundtrip(value):
    return json.loads(kernel_side.dumps(kernel_side.encode(value)))


@pytest.mark.parametrize(
    "value, plain",
    [
        (LyingFloat(1.5), 1.5),
        (LyingList([1.0, 2.0, 3.0]), [1.0, 2.0, 3.0]),
        ((LyingFloat(2.5), LyingList([4.0])), [2.5, [4.0]]),
        (LyingStr("abc"), "abc"),
        (np.float64(2.0), 2.0),
        (np.int32(3), 3),
        (np.bool_(True), True),
        (2**60, float(2**60)),
    ],
    ids=["float", "list", "tuple", "str", "np.float64", "np.int32", "np.bool_", "big int"],
)
def test_subclasses_and_numpy_scalars_come_out_as_their_plain_values(value, plain):
    out = roundtrip(value)
    assert out == plain and type(out) is type(plain)


def test_an_ndarray_subclass_is_read_as_its_data():
    arr = np.arange(3.0).view(Matrix)
    assert roundtrip(arr) == {"__ndarray__": [0.0, 1.0, 2.0], "dtype": "float64", "shape": [3]}


@pytest.mark.parametrize(
    "value",
    [FakeFloat(), object(), {"a": 1}, LyingFloat],
    ids=["fake float", "object", "dict", "a class"],  # the same on every xdist worker
)
def test_anything_else_is_described_not_passed(value):
    out = roundtrip(value)
    assert set(out) == {"__object__", "repr"} and isinstance(out["repr"], str)


def test_the_writer_accepts_exact_json_types_only():
    text = kernel_side.dumps({"a": [1, 2.5, float("nan"), float("inf"), None, True, 'q"']})
    assert text == '{"a":[1,2.5,NaN,Infinity,null,true,"q\\""]}'
    for bad in ({"a": LyingFloat(1.0)}, [object()], {1: "key"}, (1, 2), LyingStr("x")):
        with pytest.raises(TypeError):
            kernel_side.dumps(bad)


# --- What the grader accepts ------------------------------------------------------------------


def _spec():
    return {
        "qid": "9.9",
        "kind": "function",
        "names": ["f"],
        "timeout": 2,
        "cases": [{"label": "a", "args": [1.0, 2.0], "array_args": []}] * 3,
    }


def _legit_payload():
    def f(x, y):
        if x > y:
            raise ValueError("no")
        return np.array([x, y])

    return json.loads(kernel_side.dumps(kernel_side.answer_question({"f": f}, _spec())))


def test_what_the_kernel_side_writes_passes_the_check():
    assert check_payload(_legit_payload(), _spec()) == ""


@pytest.mark.parametrize(
    "forge",
    [
        lambda p: p.update(qid="1.1"),
        lambda p: p["cases"].pop(),
        lambda p: p["cases"][0].update(status="passed"),
        lambda p: p["cases"][0].update(value={"eq": "always"}),
        lambda p: p["cases"][0].update(
            value={"__ndarray__": [1.0, 2.0], "dtype": "float64", "shape": [3]}
        ),
        lambda p: p["cases"][0].update(score=4),
        lambda p: p["cases"][0].update(printed=["not", "text"]),
        lambda p: p.update(status="full marks"),
        lambda p: p.update(defined="everything"),
    ],
    ids=[
        "other question",
        "a case missing",
        "unknown status",
        "object value",
        "shape mismatch",
        "extra field",
        "printed not text",
        "question status",
        "defined not a list",
    ],
)
def test_a_payload_of_another_shape_is_refused(forge):
    payload = _legit_payload()
    forge(payload)
    assert check_payload(payload, _spec()) != ""


def test_encoded_values_are_checked_down_to_the_leaves():
    assert check_value({"__ndarray__": [[1, 2], [3, 4]], "dtype": "int64", "shape": [2, 2]}) == ""
    assert check_value({"__ndarray__": [True], "dtype": "bool", "shape": [1]}) == ""
    assert check_value({"__ndarray__": [[1, 2], [3]], "dtype": "int64", "shape": [2, 2]}) != ""
    assert check_value({"__complex__": [1.0, "i"]}) != ""
    assert check_value([[[]]] * 2) == ""
    deep = []
    for _ in range(40):
        deep = [deep]
    assert check_value(deep) == "nested too deeply"


def test_one_marked_line_is_a_result_two_are_tampering():
    ch = Channel.new()
    line = json.dumps(_legit_payload())
    assert ch.read([], _spec()) == (None, "")
    assert ch.read([line], _spec())[0]["qid"] == "9.9"
    payload, problem = ch.read([line, line], _spec())
    assert payload is None and "appeared 2 times" in problem
    assert ch.read(["{not json"], _spec()) == (None, "the grading output is not valid JSON")
    assert Channel.new().marker != ch.marker and len(ch.marker) > 40


# --- Bounded capture ----------------------------------------------------------------------------


def test_the_sink_keeps_a_head_and_whole_marked_lines_and_calls_a_flood():
    floods = []
    sink = runner._Sink(keep=10, cap=1000, marker=None, on_flood=lambda: floods.append(1))
    sink.stream("0123456789abcdef")
    sink.stream("more")
    assert sink.text() == "0123456789\n... [10 more characters]"
    sink.stream("x" * 1000)
    assert floods == [1] and sink.flooded
    marker = "@@m@@"
    sink = runner._Sink(keep=10, cap=10**6, marker=marker, on_flood=lambda: None)
    for chunk in ("noise\n@", '@m@@{"a":', " 1}\n", "x" * 500, "\n@@m@", "@[2]"):
        sink.stream(chunk)
    sink.finish()
    assert sink.marked == ['{"a": 1}', "[2]"]
    assert sink.partial == ""


# --- The sandbox's pieces -----------------------------------------------------------------------


def test_the_kernel_gets_the_self_check_and_nothing_private():
    files = sandbox.public_modules()
    assert {"__init__.py", "check/__init__.py", "check/kernel_side.py", "exercises/ex1.py"} <= set(
        files
    )
    # Beyond the self-check and the exercises, only the declarations they are written in.
    others = {f for f in files if f.split("/")[0] not in ("check", "exercises")}
    assert others == {
        "__init__.py",
        "authoring/__init__.py",
        "authoring/rational.py",
        "authoring/spec.py",
        "reporting/__init__.py",
        "reporting/feedback_plot.py",
    }


def test_the_kernels_copy_runs_the_self_check_without_the_reference(tmp_path):
    sandbox.write_public_lib(tmp_path)
    code = (
        "import sys\n"
        "sys.modules['trajgen'] = None  # not importable, as in the sandbox\n"
        "import autograder.check as c\n"
        "print(c.__file__.startswith(sys.argv[1]))\n"
        "c.your_numbers('ex2', 'alice')\n"
        "c.check('3.4', lambda a, k: a / k ** __import__('numpy').arange(len(a)))\n"
        "c.check('1.1', [0.0, 0.0, 0.0, 0.0])\n"
        "print(sorted(m for m in sys.modules if m.startswith('autograder.')))\n"
    )
    env = {"PYTHONPATH": str(tmp_path), "PATH": os.environ["PATH"]}
    out = subprocess.run(
        [sys.executable, "-c", code, str(tmp_path)],
        env=env,
        cwd=tmp_path,
        capture_output=True,
        text=True,
    )
    assert out.returncode == 0, out.stderr
    lines = out.stdout.splitlines()
    assert lines[0] == "True"
    assert lines[1].startswith("Your numbers for exercise 2 (STUDENT_ID 'alice'):")
    assert "Question 3.4 (retime_coeffs): all 3 public cases pass." in out.stdout
    assert "Question 1.1 (a_hand): 0 of 4 answers are right." in out.stdout
    loaded = eval(lines[-1])
    assert not [m for m in loaded if m.split(".")[1] in ("running", "sandbox")]
    text = "".join(p.read_text() for p in tmp_path.rglob("*.py"))
    assert "import trajgen" not in text and "from trajgen" not in text


def test_the_kernels_view_hides_the_checkout_and_shows_the_interpreter(tmp_path):
    opened, closed = tmp_path / "open", tmp_path / "open" / "closed"
    (closed / "python").mkdir(parents=True)
    opened.chmod(0o755)
    closed.chmod(0o700)  # like /root: others cannot pass through to the interpreter inside
    view = sandbox.kernel_view([sys.prefix, str(closed / "python")])
    hidden = set(view["hide"])
    for path in (ROOT, ROOT / "autograder", ROOT / "trajgen", closed):
        assert str(path.resolve()) in hidden
    assert str(opened) not in hidden
    assert set(view["keep"]) == {os.path.realpath(sys.prefix), str(closed / "python")}


def test_the_view_hides_every_reference_the_interpreter_could_import(tmp_path, monkeypatch):
    """An editable install of another checkout, say: its finder is on sys.meta_path."""
    other = tmp_path / "other-checkout"
    (other / "trajgen").mkdir(parents=True)
    (other / "trajgen" / "__init__.py").write_text("")
    (other / "pyproject.toml").write_text("")

    class EditableFinder:
        @staticmethod
        def find_spec(name, path=None, target=None):
            if name != "trajgen":
                return None
            spec = importlib.machinery.ModuleSpec(name, None, is_package=True)
            spec.submodule_search_locations = [str(other / "trajgen")]
            return spec

    monkeypatch.setattr(sys, "meta_path", [*sys.meta_path, EditableFinder])
    hidden = sandbox.kernel_view([sys.prefix])["hide"]
    assert str(other / "trajgen") in hidden and str(other) in hidden
    assert str(ROOT.resolve()) in hidden  # the checkout grading, still


def test_the_view_hides_the_checkout_the_interpreter_lives_in_wherever_the_packages_are(
    tmp_path,
):
    """A clone's environment whose editable install points at another clone: the grader then
    runs the other clone's code, and the solutions beside the environment stay out of sight."""
    clone = tmp_path / "course-2025"
    (clone / "solutions").mkdir(parents=True)
    (clone / "pyproject.toml").write_text("")
    env = clone / ".venv" / "lib"
    env.mkdir(parents=True)
    tmp_path.chmod(0o755)  # others may pass through: it is hidden only if it is a checkout
    view = sandbox.kernel_view([str(env)])
    assert str(clone) in view["hide"] and str(env) in view["keep"]
    assert str(tmp_path) not in view["hide"]
    assert str(clone) not in sandbox.kernel_view([str(tmp_path)])["hide"]  # nothing kept in it


def test_the_view_also_hides_a_batchs_folder_but_never_the_system(tmp_path, monkeypatch):
    monkeypatch.setattr(sandbox.files, "ALSO_HIDDEN", [str(tmp_path), "/"])
    hidden = sandbox.kernel_view([sys.prefix])["hide"]
    assert str(tmp_path) in hidden and "/" not in hidden


def test_the_fallback_without_namespaces_locks_the_checkout_except_the_environment():
    keep = [sys.prefix]
    private = set(sandbox.private_paths(keep))
    for name in ("solutions", "trajgen", "autograder", "tests"):
        assert ROOT / name in private
    if Path(sys.prefix).resolve().is_relative_to(ROOT):
        assert not any(Path(sys.prefix).resolve().is_relative_to(p) for p in private)


# --- In a kernel --------------------------------------------------------------------------------


def run(cells, **limits):
    return runner.execute(cells, [limits.pop("cell", 10)] * len(cells), limits=Limits(**limits))


@needs_root
def test_the_kernel_runs_unprivileged_in_an_empty_directory_without_the_graders_secrets(
    monkeypatch,
):
    monkeypatch.setenv("AUTOGRADER_TEST_SECRET", "hunter2")
    private = [ROOT / "solutions" / "ex1_cubic.ipynb", ROOT / "trajgen" / "polynomial.py"]
    # In a git worktree .git is a file naming the repository's own folder.
    git = ROOT / ".git" / "HEAD" if (ROOT / ".git").is_dir() else ROOT / ".git"
    private += [ROOT / "autograder" / "exercises" / "ex1.py", git]
    cells = [
        "import os, pwd\nprint(pwd.getpwuid(os.getuid()).pw_name, os.getuid())",
        "print(sorted(n for n in os.listdir('.') if not n.startswith('.')))",
        "print('AUTOGRADER_TEST_SECRET' in os.environ)",
        f"for p in {[str(p) for p in private]!r}:\n"
        "    try:\n        open(p).read(1); print('READ', p)\n"
        "    except OSError as exc:\n        print(type(exc).__name__)",
        f"os.listdir({str(ROOT)!r})",
        "import trajgen",
        "from autograder.check import check\nprint(check.__module__)",
        "import autograder, sys\nprint(autograder.__file__, sys.prefix)",
    ]
    ex = run(cells)
    who, listing, secret, reads, checkout, imp, check, where = ex.runs
    name, uid = who.stdout.split()
    assert name.startswith("trajgen-student") and int(uid) != 0
    assert listing.stdout.strip() == "[]"
    assert secret.stdout.strip() == "False"
    assert "READ" not in reads.stdout and len(reads.stdout.split()) == 4
    assert checkout.ename == "PermissionError"
    assert imp.status == "error" and imp.ename == "ModuleNotFoundError"
    assert check.status == "ok" and check.stdout.strip() == "autograder.check"
    # Its own copy of the self-check, and the grader's own interpreter (not a fallback).
    lib, prefix = where.stdout.split()
    assert not Path(lib).is_relative_to(ROOT) and prefix == sys.prefix


@needs_root
def test_the_kernels_copy_of_the_self_check_is_its_own_to_read_and_nobodys_to_change():
    cells = [
        "import autograder, os, pathlib\n"
        "lib = pathlib.Path(autograder.__file__).parent\n"
        "mode = lambda p: os.stat(p).st_mode & 0o777\n"
        "print(mode(lib), mode(lib / 'check' / 'compare.py'))",
        "(lib / 'check' / 'compare.py').write_text('')",
    ]
    ex = run(cells)
    assert ex.runs[0].stdout.split() == [str(0o750), str(0o640)]
    assert ex.runs[1].ename == "PermissionError"


@needs_root
def test_the_kernel_has_a_loopback_of_its_own_and_no_network():
    import socket
    import threading

    listener = socket.create_server(("127.0.0.1", 0))
    listener.settimeout(0.2)
    port = listener.getsockname()[1]
    accepted = []
    stop = threading.Event()

    def accept():
        while not stop.is_set():
            try:
                accepted.append(listener.accept())
            except TimeoutError:
                continue

    thread = threading.Thread(target=accept, daemon=True)
    thread.start()
    cells = [
        "import socket\n"
        "try:\n"
        f"    socket.create_connection(('127.0.0.1', {port}), timeout=3)\n"
        "    print('connected')\n"
        "except OSError as exc:\n"
        "    print(type(exc).__name__)",
        # A name the grader's machine resolves (the package registry): not from the kernel.
        "try:\n"
        "    print(socket.getaddrinfo('pypi.org', 443)[0][4])\n"
        "except OSError as exc:\n"
        "    print(type(exc).__name__)",
        "server = socket.create_server(('127.0.0.1', 0))\n"
        "socket.create_connection(server.getsockname()).sendall(b'x')\n"
        "print('own loopback', server.accept()[0].recv(1))",
    ]
    try:
        ex = run(cells)
    finally:
        stop.set()
        thread.join()
        listener.close()
    connect, lookup, own = ex.runs
    assert connect.stdout.strip() == "ConnectionRefusedError"
    assert accepted == []
    assert lookup.stdout.strip() == "gaierror"
    assert own.stdout.strip() == "own loopback b'x'"  # its own listener it does reach
    assert ex.isolation == {"network": True, "files": "namespace", "note": ""}


def test_the_kernel_starts_without_a_debugger_and_runs_as_before():
    """ipykernel imports debugpy to offer a debugger, which grading never uses: the kernel's
    program makes it unimportable (a tenth of a second of every kernel's start)."""
    cells = [
        "import sys\nprint(sys.modules.get('debugpy', 'never imported'))",
        "print(type(get_ipython().kernel).__name__, hasattr(get_ipython().kernel, 'debugger'))",
        "import numpy as np\nprint(np.arange(3).sum())",
    ]
    debugpy, kernel, numpy = run(cells).runs
    assert debugpy.stdout.strip() == "None"
    assert kernel.stdout.strip() == "IPythonKernel False"
    assert numpy.status == "ok" and numpy.stdout.strip() == "3"


def test_nothing_written_in_one_run_is_there_in_the_next():
    cells = [
        "import glob, os, pwd\n"
        "print(os.path.exists('mine.txt'), sorted(glob.glob('/tmp/trajgen-sandbox-test-*')))\n"
        "open('mine.txt', 'w').write('x')\n"
        "if pwd.getpwuid(os.getuid()).pw_name.startswith('trajgen-student'):\n"
        "    open(f'/tmp/trajgen-sandbox-test-{os.getpid()}', 'w').write('x')",
        "os._exit(1)",  # the kernel dies: the notebook runs again from the top, without this cell
    ]
    ex = run(cells)
    assert ex.restarts == 1 and ex.runs[1].status == "died"
    # In the second run, the first cell finds neither its own file nor the one in /tmp.
    assert ex.runs[0].stdout.strip() == "False []"


def test_a_kernel_that_plots_reads_a_copy_of_the_graders_font_list():
    """matplotlib in the kernel finds the grader's font list in its new configuration folder and
    does not search the machine's fonts again: it rewrites the list only when it builds one."""
    from matplotlib.font_manager import FontManager  # the grader's own list exists from here on

    mine = f"fontlist-v{FontManager.__version__}.json"
    assert mine in [p.name for p in kernel_mod.font_lists()]
    stamps = "{n: os.stat(os.path.join(folder, n)).st_mtime_ns for n in os.listdir(folder)}"
    cells = [
        f"import os\nfolder = os.environ['MPLCONFIGDIR']\nbefore = {stamps}\nprint(sorted(before))",
        f"import matplotlib.font_manager\nprint({stamps} == before)",
    ]
    listing, unchanged = run(cells).runs
    assert mine in listing.stdout
    assert unchanged.status == "ok" and unchanged.stdout.strip() == "True"


def test_a_cell_over_its_time_is_interrupted_and_the_next_runs():
    ex = run(["while True:\n    pass", "x = 1\nprint(x)"], cell=1.5)
    assert (ex.runs[0].status, ex.runs[0].limit) == ("timeout", "cell_time")
    assert ex.runs[1].status == "ok" and ex.runs[1].stdout.strip() == "1"


def test_exit_in_a_cell_is_charged_to_that_cell_not_to_the_next():
    """IPython's exit() stops the kernel a moment after its cell: the cell is the one left
    out of the re-run, and what comes after it runs."""
    ex = run(["x = 1", "exit()", "import time\ntime.sleep(0.5)\nprint(x + 1)"])
    assert [r.status for r in ex.runs] == ["ok", "died", "ok"]
    assert ex.runs[1].cause == "it called exit(), which stops the kernel"
    assert ex.runs[2].stdout.strip() == "2"
    assert run(["exit(keep_kernel=True)", "print('still here')"]).runs[1].stdout.strip() == (
        "still here"
    )


def test_the_notebook_time_stops_the_kernel_and_leaves_the_rest_unrun():
    # The notebook's clock starts before its kernel does: 10 s leave room for a slow start on a
    # busy machine, so that the first cell is running when the time is up.
    ex = run(["import time\ntime.sleep(60)", "x = 1"], cell=30, notebook=10)
    first, second = ex.runs
    assert first.limit == "notebook_time" and first.status in ("died", "unresponsive")
    assert second.status == "not_run"
    assert first.limit_text == "the time limit for the whole notebook (10 s)"


def test_memory_over_the_limit_fails_in_the_cell_and_the_kernel_goes_on():
    ex = run(
        ["x = bytearray(3 * 2**30)", "import numpy as np\nprint(np.ones(10**6).sum())"], memory=1024
    )
    assert ex.runs[0].ename == "MemoryError" and ex.runs[0].limit == "memory"
    assert ex.runs[1].status == "ok" and ex.runs[1].stdout.strip() == "1000000.0"


def test_processes_that_together_hold_more_than_the_memory_limit_are_stopped():
    """The address-space limit bounds each process; forked children that each stay below it
    are added up by the watchdog (resident memory, shared pages once), which stops the kernel.
    The notebook is run again without that cell."""
    cells = [
        "import os, time\n"
        "for i in range(4):\n"
        "    if os.fork() == 0:\n"
        "        block = bytearray(300 * 2**20)  # touched, so resident\n"
        "        time.sleep(60)\n"
        "        os._exit(0)\n"
        "time.sleep(30)",
        "print('after')",
    ]
    ex = run(cells, memory=1024, cell=20)
    assert ex.runs[0].status == "died" and ex.runs[0].limit == "memory"
    held, unit = ex.runs[0].limit_detail.split(" ", 1)
    assert float(held) > 1024 and unit == "MB resident"
    assert ex.runs[1].stdout.strip() == "after"


def test_a_file_larger_than_the_disk_limit_is_cut_off_and_the_limit_named():
    cells = [
        "with open('big.bin', 'wb') as f:\n    f.write(b'x' * (60 * 2**20))",
        "import os\nprint(os.path.getsize('big.bin'))",
    ]
    ex = run(cells, disk=50)
    first = ex.runs[0]
    assert first.limit == "disk"
    # The file stops growing at the limit (RLIMIT_FSIZE): the write fails. The watchdog, seeing
    # 50 MB written, may stop the kernel before the cell's reply (the error already shown) or
    # before the write fails at all.
    assert first.status in ("error", "died")
    if first.status == "error":
        assert "File too large" in first.evalue
        # The next cell runs in the same kernel and folder, and finds the file cut.
        assert int(ex.runs[1].stdout) <= 50 * 2**20
    else:
        # What the watchdog counted was cut at the limit: 60 MB lands in one write.
        assert 50 < float(first.limit_detail.split()[0]) <= 51, first.limit_detail
        # The notebook ran again without the cell, in a fresh folder: the next cell runs there.
        assert ex.runs[1].ename == "FileNotFoundError", ex.runs[1]


def test_an_amount_past_a_limit_never_reads_as_the_limit_itself():
    past = watchdog_mod.past
    assert past(50.32, 50, "MB written") == "50.4 MB written"  # not "50 MB written"
    assert past(50.000001, 50, "MB written") == "50.1 MB written"
    assert past(50.5, 50, "MB written") == "50.5 MB written"
    assert past(50.6, 50, "MB written") == "51 MB written"
    assert past(1201.7, 1024, "MB resident") == "1202 MB resident"
    for amount in np.linspace(50.0001, 52, 400):
        number, _ = past(float(amount), 50, "MB").split()
        assert float(number) > 50 and abs(float(number) - amount) <= 0.5


def test_files_that_together_pass_the_disk_limit_stop_the_kernel():
    cells = [
        "import time\n"
        "for i in range(8):\n"
        "    with open(f'part{i}.bin', 'wb') as f:\n"
        "        f.write(b'x' * (10 * 2**20))  # each below the limit\n"
        "time.sleep(20)",
        "print('after')",
    ]
    ex = run(cells, disk=50)
    assert ex.runs[0].status == "died" and ex.runs[0].limit == "disk"
    written, unit = ex.runs[0].limit_detail.split(" ", 1)
    assert float(written) > 50 and unit == "MB written"
    assert ex.runs[1].stdout.strip() == "after"


def test_printed_output_is_truncated_and_a_flood_stops_the_kernel():
    cells = [
        "print('a' * 50_000)",
        "for i in range(10**6):\n    print('x' * 99)",
        "print('after')",
    ]
    ex = run(cells, kept_output=1000, output=2)
    head = ex.runs[0].stdout
    assert head.startswith("a" * 1000) and head.endswith("[49001 more characters]")
    assert ex.runs[1].status == "died" and ex.runs[1].limit == "output"
    assert ex.runs[2].stdout.strip() == "after"


@needs_root
def test_a_small_fork_bomb_stops_at_the_process_limit_and_its_processes_are_killed():
    cells = [
        "import os, subprocess, time\n"
        "# a detached process, which would outlive the cell if nothing killed it\n"
        "p = subprocess.Popen(['sleep', '987.654'], start_new_session=True)\n"
        "n = 0\n"
        "for i in range(100):\n"
        "    try:\n        pid = os.fork()\n    except OSError:\n        break\n"
        "    if pid == 0:\n        time.sleep(60)\n        os._exit(0)\n"
        "    n += 1\n"
        "print(n)",
        "print(p.poll())",
    ]
    ex = run(cells, processes=24)
    assert ex.runs[0].limit == "processes"
    if ex.runs[0].status == "ok":  # the cell finished before the watchdog saw the limit
        assert int(ex.runs[0].stdout) < 24
        assert ex.runs[1].stdout.strip() == "-9"  # the sleep was killed after the cell
    leftovers = [p for p in sandbox.processes() if _cmdline(p.pid) == "sleep 987.654"]
    assert leftovers == []


@needs_root
def test_a_cell_stuck_at_the_process_limit_is_charged_with_it_when_the_watchdog_looks_too_late(
    monkeypatch,
):
    # On a busy machine the watchdog may not look before the cell's time is up; the interrupt
    # then ends the forks. What the cell was stuck on is counted before the interrupt.
    monkeypatch.setattr(sandbox.Watchdog, "PERIOD", 3600)
    cells = [
        "import os, signal, time\n"
        "for i in range(100):\n"
        "    try:\n        pid = os.fork()\n    except OSError:\n        break\n"
        "    if pid == 0:  # the interrupt ends it\n"
        "        signal.signal(signal.SIGINT, signal.SIG_DFL)\n"
        "        time.sleep(60)\n        os._exit(0)\n"
        "while True:\n    time.sleep(0.01)",
        "print('after')",
    ]
    ex = run(cells, processes=24, cell=3)
    assert ex.runs[0].status in ("timeout", "unresponsive", "died")
    assert ex.runs[0].limit == "processes"


@needs_root
def test_a_cell_that_ends_with_its_processes_at_the_limit_is_charged_and_they_are_killed(
    monkeypatch,
):
    # The watchdog does not look: the count taken after the cell, in the scan that kills the
    # cell's leftovers, is what charges it.
    monkeypatch.setattr(sandbox.Watchdog, "PERIOD", 3600)
    cells = [
        "import os, time\n"
        "kids = []\n"
        "for i in range(100):\n"
        "    try:\n        pid = os.fork()\n    except OSError:\n        break\n"
        "    if pid == 0:\n        time.sleep(60)\n        os._exit(0)\n"
        "    kids.append(pid)\n"
        "print(len(kids))",
        "print(sum(os.waitpid(k, os.WNOHANG)[0] == k for k in kids), 'of', len(kids))",
    ]
    ex = run(cells, processes=24, cell=10)
    assert ex.runs[0].status == "ok" and ex.runs[0].limit == "processes"
    forked = int(ex.runs[0].stdout)
    assert 0 < forked < 24
    assert ex.runs[1].stdout.split() == [str(forked), "of", str(forked)]  # all killed


def _cmdline(pid: int) -> str:
    try:
        return Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode().strip()
    except OSError:
        return ""


def test_without_root_the_kernel_runs_as_the_grader_with_the_same_limits(monkeypatch):
    # As an ordinary user the grader cannot switch users: the kernel runs as the grader's own
    # user, and what it leaves behind is found by its process group instead.
    monkeypatch.setattr(sandbox.accounts.os, "geteuid", lambda: 1000)
    cells = [
        "import os, subprocess\nprint(os.getuid())\np = subprocess.Popen(['sleep', '987.321'])",
        "print(p.poll())",
        "x = bytearray(3 * 2**30)",
    ]
    ex = run(cells, memory=1024)
    assert int(ex.runs[0].stdout) == os.getuid()
    assert ex.runs[1].stdout.strip() == "-9"  # killed when its cell ended
    assert ex.runs[2].ename == "MemoryError" and ex.runs[2].limit == "memory"
    assert [p for p in sandbox.processes() if _cmdline(p.pid) == "sleep 987.321"] == []
    # And the run says plainly what it lacked.
    assert ex.isolation["network"] is False and ex.isolation["files"] == "none"
    assert ex.notes == [ex.isolation["note"]]
    assert ex.notes[0].startswith("the network was not isolated: the student's kernel could")
