"""The kernel's launcher: run by the grader's interpreter, as the grader's user, in front of the
kernel's command. ``python -I -S launch.py CONFIG [COMMAND...]``.

CONFIG is JSON: ``rlimits`` (``[name, value]`` pairs of :mod:`resource`), ``uid`` and ``gid`` (the
account to drop to, or null), ``cwd``, and ``view`` (null, or ``{"hide": [...], "keep": [...]}``).
With a view (root only) the launcher first gives itself a mount namespace and a network namespace
of its own, in which

- each folder of ``hide`` is covered by an empty ``tmpfs`` (outermost first), and the folders of
  ``keep`` inside it are bound back at their own paths, so the kernel sees the interpreter and
  its own folder but not the checkout, the reference or the grader; nothing outside the
  namespace changes, not even a mode;
- the network is a loopback of its own and nothing else: no connection leaves, no name resolves
  (the kernel talks to the grader over Unix sockets in its own folder).

Then it sets the limits, drops to the account and ``exec``\\ s COMMAND in the same process (so the
kernel keeps the process id and group the grader started). Without COMMAND it exits 0 once all
that worked: that is how the grader learns whether it can make namespaces here. It imports only
the standard library (``-I -S``: nothing of the checkout or of site-packages is imported as root).
"""

import ctypes
import fcntl
import json
import os
import resource
import socket
import struct
import sys

CLONE_NEWNS, CLONE_NEWNET = 0x00020000, 0x40000000
MS_NOSUID, MS_NODEV, MS_BIND, MS_REC, MS_PRIVATE = 0x2, 0x4, 0x1000, 0x4000, 0x40000
SIOCGIFFLAGS, SIOCSIFFLAGS, IFF_UP = 0x8913, 0x8914, 0x1
PR_SET_NO_NEW_PRIVS = 38
#: Exit status when the namespaces or the view could not be made (the message is on stderr).
NO_VIEW = 97

_libc = ctypes.CDLL(None, use_errno=True)


def _call(result: int, what: str) -> None:
    if result != 0:
        errno = ctypes.get_errno()
        raise OSError(errno, f"{what}: {os.strerror(errno)}")


def _mount(source, target: str, fstype, flags: int, data=None) -> None:
    enc = [None if s is None else str(s).encode() for s in (source, target, fstype, data)]
    _call(_libc.mount(enc[0], enc[1], enc[2], flags, enc[3]), f"mount {target}")


def _inside(path: str, folder: str) -> bool:
    return path == folder or path.startswith(folder.rstrip("/") + "/")


def build_view(hide: list[str], keep: list[str]) -> None:
    """Cover each folder of ``hide`` with an empty tmpfs and bind the folders of ``keep`` inside
    it back (through a descriptor opened before the cover, which still reaches them)."""
    _mount(None, "/", None, MS_REC | MS_PRIVATE)  # nothing done here reaches the host
    keep = sorted(keep, key=lambda p: p.count("/"))  # a kept folder before those inside it
    for folder in sorted(hide, key=lambda p: p.count("/")):
        if not os.path.isdir(folder):  # under a folder covered already
            continue
        inside = [k for k in keep if _inside(k, folder) and os.path.isdir(k)]
        fds = [os.open(k, os.O_PATH | os.O_DIRECTORY) for k in inside]
        mode = "0711" if inside else "0700"  # others may only pass through to what is kept
        _mount("tmpfs", folder, "tmpfs", MS_NOSUID | MS_NODEV, f"mode={mode},size=64k")
        for k, fd in zip(inside, fds):
            os.makedirs(k, mode=0o711, exist_ok=True)
            _mount(f"/proc/self/fd/{fd}", k, None, MS_BIND | MS_REC)
            os.close(fd)


def loopback_up() -> None:
    """A new network namespace starts with its loopback down."""
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        request = struct.pack("16sH", b"lo", 0)
        flags = struct.unpack("16sH", fcntl.ioctl(s, SIOCGIFFLAGS, request)[:18])[1]
        fcntl.ioctl(s, SIOCSIFFLAGS, struct.pack("16sH", b"lo", flags | IFF_UP))


def main(argv: list[str]) -> None:
    cfg = json.loads(argv[1])
    view = cfg.get("view")
    if view is not None:
        try:
            _call(_libc.unshare(CLONE_NEWNS | CLONE_NEWNET), "unshare")
            build_view(view["hide"], view["keep"])
            loopback_up()
        except OSError as exc:
            sys.stderr.write(f"the kernel's namespaces could not be made: {exc}\n")
            sys.exit(NO_VIEW)
    for name, value in cfg["rlimits"]:
        resource.setrlimit(getattr(resource, name), (value, value))
    if cfg["uid"] is not None:
        os.setgroups([])
        os.setgid(cfg["gid"])
        os.setuid(cfg["uid"])
    try:
        _libc.prctl(PR_SET_NO_NEW_PRIVS, 1, 0, 0, 0)  # no setuid programs
    except AttributeError:
        pass
    os.umask(0o077)
    os.chdir(cfg["cwd"])
    if len(argv) > 2:
        os.execv(argv[2], argv[2:])


if __name__ == "__main__":
    main(sys.argv)
