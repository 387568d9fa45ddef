"""Limits and isolation for the student's kernel.

A grading gets a :class:`Sandbox`: a fresh directory, an account to run the kernel as, resource
limits, a watchdog, and the means to kill everything the kernel started.

- **Account.** When the grader runs as root, the kernel runs as an unprivileged user
  ``trajgen-student<N>`` (created with ``useradd`` when missing). ``N`` is a slot held with a lock
  for the whole grading, so two gradings running at once never share a user: the process limit,
  the processes killed afterwards and the files cleaned up all go by user. Without root the
  kernel runs as the grader's own user; the limits, the fresh directory and the process-group
  kill still apply, the isolation below does not, and the results say so.
- **Isolation** (:class:`Isolation`). As root, the kernel starts in a mount namespace and a
  network namespace of its own (:mod:`.launch`). In the first, the source checkout, the
  reference implementation and the grader's package are covered by empty folders, with the
  interpreter's folders and the sandbox's own bound back in: the kernel cannot read the
  solutions, the hidden-case generators or the git history, and nothing on disk changes. In the
  second it has a loopback of its own and no other network: it talks to the grader over Unix
  sockets (jupyter_client's ``ipc`` transport). Where namespaces cannot be made (a container
  without the capability), the grader takes "other" permissions off those files instead and
  the results say that the network was not isolated.
- **Files.** The kernel starts in an empty directory of its own (its ``HOME`` and ``TMPDIR``), a new
  one for every run of the notebook, with a clean environment. The self-check modules it may
  import are copies in a folder on ``PYTHONPATH`` that only the kernel's account may read and
  none may change. The grader never reads anything the
  kernel writes; results come back only as JSON text (:mod:`autograder.running.channel`).
- **Limits** (:class:`Limits`): time per cell and for the whole notebook; memory (``RLIMIT_AS``
  per process, and the total resident size of the sandbox's processes); processes and threads
  (``RLIMIT_NPROC``); printed output per cell; bytes written. A limit that is hit kills the
  kernel's process group and every process of the sandbox account, and the result names it.

One module each: :mod:`.limits`, :mod:`.processes`, :mod:`.accounts` (who the kernel runs as),
:mod:`.files` (what it may read), :mod:`.watchdog`, :mod:`.launch` (the launcher in front of the
kernel: namespaces, limits, dropping to the account, ``exec``) and :mod:`.kernel` (set up through
the kernel manager :class:`SandboxKernelManager`).
"""

from .accounts import Account, SandboxError, account, give, kill_account
from .files import kernel_view, lock_private, private_paths, public_modules, write_public_lib
from .kernel import (
    Isolation,
    Sandbox,
    SandboxKernelManager,
    find_interpreter,
    isolation,
    sandbox,
)
from .limits import LIMIT_TEXT, Limits
from .processes import processes
from .watchdog import Watchdog

__all__ = [
    "LIMIT_TEXT",
    "Account",
    "Isolation",
    "Limits",
    "Sandbox",
    "SandboxError",
    "SandboxKernelManager",
    "Watchdog",
    "account",
    "find_interpreter",
    "give",
    "isolation",
    "kernel_view",
    "kill_account",
    "lock_private",
    "private_paths",
    "processes",
    "public_modules",
    "sandbox",
    "write_public_lib",
]
