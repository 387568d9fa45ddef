"""Chromium installed behind the first tests: ``scripts/ensure-chromium --background`` holds a
lock while it installs, and the browser tests wait for it before they start the browser."""

import re
import subprocess
from pathlib import Path

import chromium_launch
from chromium_launch import CHROMIUM, chromium_missing

ROOT = Path(__file__).resolve().parents[1]


def test_the_script_and_the_tests_agree_on_the_lock_and_the_log():
    script = (ROOT / "scripts" / "ensure-chromium").read_text()
    assert re.search(r"^LOCK=(\S+)$", script, re.M).group(1) == chromium_launch.INSTALL_LOCK
    assert re.search(r"^LOG=(\S+)$", script, re.M).group(1) == chromium_launch.INSTALL_LOG
    assert "ensure-chromium --background" in (ROOT / "Makefile").read_text()


def test_the_browser_tests_wait_until_the_install_lets_go_of_its_lock(tmp_path, monkeypatch):
    lock, done = tmp_path / "install.lock", tmp_path / "installed"
    monkeypatch.setattr(chromium_launch, "INSTALL_LOCK", str(lock))
    holder = subprocess.Popen(
        ["bash", "-c", f"exec 9>{lock}; flock 9; echo held; sleep 1; touch {done}"],
        stdout=subprocess.PIPE,
    )
    try:
        assert holder.stdout.readline() == b"held\n"
        missing = chromium_missing()
        assert done.exists()  # it returned only once the install had ended
    finally:
        holder.wait(timeout=30)
    assert missing is None or missing.startswith(f"{CHROMIUM} is missing")


def test_without_chromium_the_tests_say_how_to_install_it_and_show_the_logs_end(
    tmp_path, monkeypatch
):
    log = tmp_path / "install.log"
    log.write_text("E: Unable to locate package chromium\n")
    monkeypatch.setattr(chromium_launch, "CHROMIUM", str(tmp_path / "chromium"))
    monkeypatch.setattr(chromium_launch, "INSTALL_LOCK", str(tmp_path / "none.lock"))
    monkeypatch.setattr(chromium_launch, "INSTALL_LOG", str(log))
    missing = chromium_missing()
    assert "sudo apt-get install -y chromium chromium-driver" in missing
    assert missing.endswith("E: Unable to locate package chromium\n")
