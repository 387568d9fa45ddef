"""Limits and isolation for the student's kernel.

A grading gets a :class:`Sandbox`: a fresh directory, an account to run the kernel as, resource
limits, a watchdog, and the means to kill everything the kernel started.

- **Account.** When the grader runs as root, the kernel runs as an unprivileged user
  ``trajgen-student<N>`` (created with ``useradd`` when missing). ``N`` is a slot held with a lock
  for the whole grading, so two gradings running at once never share a user: the process limit,
  the processes killed afterwards and the files cleaned up all go by user. The grader first takes
  "other" access away from the reference implementation, the grader's package (hidden-case
  generators included) and, in a source checkout, every entry of the checkout (solutions, git
  history, built books) except the Python environment the kernel needs. Without root the kernel
  runs as the grader's own user; the limits, the fresh directory and the process-group kill still
  apply, the file protection does not.
- **Files.** The kernel starts in an empty directory of its own (its ``HOME`` and ``TMPDIR``), a new
  one for every run of the notebook, with a clean environment. The self-check modules it may
  import are copies in a read-only directory on ``PYTHONPATH``. The grader never reads anything the
  kernel writes; results come back only as JSON text (:mod:`autograder.running.channel`).
- **Limits** (:class:`Limits`): time per cell and for the whole notebook; memory (``RLIMIT_AS``
  per process, and the total resident size of the sandbox's processes); processes and threads
  (``RLIMIT_NPROC``); printed output per cell; bytes written. A limit that is hit kills the
  kernel's process group and every process of the sandbox account, and the result names it.

One module each: :mod:`.limits`, :mod:`.processes`, :mod:`.accounts` (who the kernel runs as),
:mod:`.files` (what it may read), :mod:`.watchdog` and :mod:`.kernel` (set up through the kernel
manager :class:`SandboxKernelManager`: its launch command is a small wrapper that sets the
limits, drops to the account and ``exec``\\ s the kernel).
"""

from .accounts import Account, SandboxError, account, give, kill_account
from .files import lock_private, private_paths, public_modules, write_public_lib
from .kernel import Sandbox, SandboxKernelManager, find_interpreter, sandbox
from .limits import LIMIT_TEXT, Limits
from .processes import processes
from .watchdog import Watchdog

__all__ = [
    "LIMIT_TEXT",
    "Account",
    "Limits",
    "Sandbox",
    "SandboxError",
    "SandboxKernelManager",
    "Watchdog",
    "account",
    "find_interpreter",
    "give",
    "kill_account",
    "lock_private",
    "private_paths",
    "processes",
    "public_modules",
    "sandbox",
    "write_public_lib",
]
