"""The README's examples run as printed."""

import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()


def _blocks(lang):
    return re.findall(rf"```{lang}\n(.*?)```", README, flags=re.S)


def test_python_example_runs(tmp_path, monkeypatch):
    monkeypatch.setenv("BEARING_APP_CACHE_DIR", str(tmp_path))
    (code,) = _blocks("python")
    ns = {}
    exec(compile(code, "README.md", "exec"), ns)
    assert ns["tr"].success and 0 < ns["res"]["DET"] <= 1
    assert len(ns["table"]) == 100 and set(ns["table"].law) == {"constant", "stepped"}


def test_the_two_commands_are_make_targets():
    first = _blocks("bash")[0].splitlines()
    assert [line.split()[:2] for line in first] == [["make", "serve"], ["make", "test"]]
    makefile = (ROOT / "Makefile").read_text()
    assert re.search(r"^serve:", makefile, re.M) and re.search(r"^test:", makefile, re.M)
    assert (ROOT / ".ci" / "run").read_text().strip().endswith("exec make test")


@pytest.mark.parametrize("line", [l for l in _blocks("bash")[1].splitlines() if l.strip()])
def test_cli_examples_parse(line):
    """Every CLI example names real options (checked with --help, which parses them all)."""
    cmd = line.split("#")[0].split(";")[0].split()
    assert cmd[0] == "bearing-app"
    out = subprocess.run([sys.executable, "-m", "bearing_app", cmd[1], "--help"],
                         capture_output=True, text=True)
    assert out.returncode == 0
    for opt in (w for w in cmd[2:] if w.startswith("--")):
        assert opt in out.stdout, f"{opt} is not an option of bearing-app {cmd[1]}"
