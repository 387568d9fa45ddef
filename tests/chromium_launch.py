"""How the browser tests launch Debian's Chromium (never a downloaded browser)."""

CHROMIUM = "/usr/bin/chromium"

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
