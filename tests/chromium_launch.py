"""How the browser tests launch Debian's Chromium (never a downloaded browser)."""

import fcntl
import os
import time
from pathlib import Path

import pytest

CHROMIUM = "/usr/bin/chromium"
#: Held by ``scripts/ensure-chromium --background`` (``make test``) while it installs Chromium
#: behind the first tests; its output goes to the log.
INSTALL_LOCK = "/tmp/trajgen-chromium-install.lock"
INSTALL_LOG = "/tmp/trajgen-chromium-install.log"

# Debian's wrapper does not add --disable-dev-shm-usage itself; the rest keep Chromium quiet and
# offline. The resolver rule makes any name other than 127.0.0.1 unresolvable, so even
# Chromium's own background requests cannot leave the machine.
CHROMIUM_ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-dev-shm-usage",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--host-resolver-rules=MAP * ~NOTFOUND, EXCLUDE 127.0.0.1",
]


def chromium_missing(within: float = 900.0) -> str | None:
    """Why the browser tests cannot start Chromium, or None once it is there. An install still
    running in the background is waited for (up to ``within`` seconds)."""
    try:
        fd = os.open(INSTALL_LOCK, os.O_RDONLY)
    except FileNotFoundError:
        fd = None  # no install was started here
    if fd is not None:
        deadline = time.monotonic() + within
        try:
            while True:
                try:
                    fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)
                    break
                except BlockingIOError:
                    if time.monotonic() > deadline:
                        return f"Chromium's install went on past {within:.0f} s ({INSTALL_LOG})"
                    time.sleep(0.5)
        finally:
            os.close(fd)
    if Path(CHROMIUM).exists():
        return None
    log = Path(INSTALL_LOG)
    tail = log.read_text(errors="replace")[-2000:] if log.is_file() else ""
    how = (
        f"{CHROMIUM} is missing; `make test` installs it as root, or run: "
        "sudo apt-get update && sudo apt-get install -y chromium chromium-driver"
    )
    return how + (f"\n{INSTALL_LOG}:\n{tail}" if tail else "")


def require_chromium() -> None:
    """Fail the test that needs Chromium, saying why, when :func:`chromium_missing` finds it
    missing."""
    missing = chromium_missing()
    if missing:
        pytest.fail(missing)
