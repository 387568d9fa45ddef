"""Shared fixtures. Figures render off-screen; nothing here needs a display."""

import os
import shutil
import tempfile
from pathlib import Path

import matplotlib
import pytest

matplotlib.use("Agg")
os.environ.pop("TRAJGEN_STATIC", None)  # tests see the live (widget) form unless they ask

ROOT = Path(__file__).resolve().parents[1]

# The authoring guide's example exercise runs only in a course that registers its folder
# (AUTOGRADER_EXERCISES): test_autograder_example.py builds that course, grades the notebook and
# runs its self-check there. nbval, which would run it without the folder, leaves it alone.
collect_ignore_glob = ["example_exercise/*.ipynb"]


def pytest_configure(config):
    """A folder the whole session shares, xdist workers included (they inherit the variable):
    gradings made by one worker are read by the others (``submissions/cache.py``)."""
    if "TRAJGEN_TEST_SHARED" not in os.environ:
        os.environ["TRAJGEN_TEST_SHARED"] = tempfile.mkdtemp(prefix="trajgen-tests-")
        config.add_cleanup(
            lambda: shutil.rmtree(os.environ.pop("TRAJGEN_TEST_SHARED"), ignore_errors=True)
        )


def _module_shares_a_fixture(item) -> bool:
    """Whether the test uses a module- or session-scoped fixture of its own module (a server, a
    browser, a graded batch): such a fixture is set up once per worker that runs the module."""
    module = item.nodeid.split("::")[0]
    return any(
        d.scope in ("module", "session") and d.baseid == module
        for defs in getattr(item, "_fixtureinfo", None).name2fixturedefs.values()
        for d in defs
    )


#: Left out of ``make check`` (marked slow): modules whose tests start the grader's kernels or
#: compare hundreds of rendered frames, the drags through the live canvas (every mouse event is
#: drawn), the figures' static forms and sweeps of extreme control values (every frame is
#: drawn), and the heaviest solves.
SLOW_NAMES = ("test_static_form", "test_extreme_values_never_raise")
SLOW_TESTS = {
    "tests/test_optimization.py::test_turn_rate_weight_trades_turning_for_speed",
    "tests/test_optimization.py::test_goal_heading_is_taken_modulo_two_pi",
    "tests/test_optimization.py::test_speed_bound_binds_when_the_free_optimum_exceeds_it",
    "tests/test_optimization.py::test_nlp_is_no_worse_than_constant_inputs_that_reach_the_goal",
    "tests/test_tracking.py::test_without_disturbance_all_three_reach_the_goal",
    "tests/test_autograder_variants.py::test_the_self_checks_own_answers_agree_with_the_reference",
    "tests/test_autograder_variants.py::test_every_students_numbers_tell_the_named_mistakes_apart",
}
SLOW_MODULES = {
    "test_autograder_adversarial",
    "test_autograder_batch",
    "test_autograder_class_report",
    "test_autograder_cli",
    "test_autograder_example",
    "test_autograder_grade",
    "test_autograder_gradescope",
    "test_autograder_isolation",
    "test_autograder_misconceptions",
    "test_autograder_real_code",
    "test_autograder_sandbox",
    "test_autograder_scan",
    "test_autograder_variants",
    "test_widget_blit",
    "test_widget_handles",
    "test_widget_static",
}


#: The longest groups, started first so that the workers finish together. xdist hands each of
#: its n workers two groups at the start (worker k the k-th and the (n+k)-th), so with the
#: three workers of ``make test`` on two cores the order pairs the longest with the shortest.
LONGEST = (
    "tests/test_book_browser.py",  # both editions of the book built, then browsed
    "tests/test_lab_e2e.py",  # every chapter and exercise in JupyterLab, and the drags
    "tests/test_autograder_grade.py",
    "tests/test_setup.py",  # an environment made by pip, and two JupyterLab servers
    "tests/test_autograder_adversarial.py",  # a batch of hostile submissions
)


@pytest.hookimpl(tryfirst=True)
def pytest_collection_modifyitems(config, items):
    """Order, marks and groups. Groups are for ``pytest-xdist --dist loadgroup`` (``make
    test``): the cells of a notebook share its kernel (nbval), and the tests of a module that
    shares a fixture run on one worker, so that each server, browser or build starts once. Other
    tests spread over the workers one by one."""
    first = {module: i for i, module in enumerate(LONGEST)}
    items.sort(key=lambda item: first.get(item.nodeid.split("::")[0], len(LONGEST)))
    for item in items:
        path = Path(str(item.fspath))
        if (
            path.stem in SLOW_MODULES
            or item.name.startswith(SLOW_NAMES)
            or item.nodeid.split("[")[0] in SLOW_TESTS
        ):
            item.add_marker(pytest.mark.slow)
        if path.suffix == ".ipynb":
            group = path.relative_to(ROOT).as_posix()
        elif _module_shares_a_fixture(item):
            group = item.nodeid.split("::")[0]
        else:
            continue
        item.add_marker(pytest.mark.xdist_group(group))
