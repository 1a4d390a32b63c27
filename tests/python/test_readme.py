"""Every code block of README.md runs (issue 20), in order, in one scratch folder, and prints what README shows:

- ```python blocks run in a fresh interpreter; a plain ``` block right after one is its expected output;
- ``` blocks of "$ command" lines run in bash (the installed ``hmmotion`` on PATH), each command's expected output
  being the lines after it;
- ``` blocks of ">>>" lines are doctests;
- ```bash blocks are the install and test commands themselves (what CI runs), so they are not run again here,
  but the quickstart output README shows after the install command is compared with ``hmmotion quickstart``.

Times (``1.97 s``, ``0.04 ms``) are compared as "a time", everything else character for character.
"""

import doctest
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[2] / "README.md"
TIME = re.compile(r"\b\d+(\.\d+)?(e[-+]?\d+)? ?(s|ms|µs|us)\b")
pytestmark = pytest.mark.slow  # the whole tour: about a minute


def blocks(text: str):
    """[(language, body, first line number)] of README's fenced blocks."""
    out, lines, i = [], text.splitlines(), 0
    while i < len(lines):
        m = re.match(r"^```(\w*)\s*$", lines[i])
        if m:
            j = i + 1
            while not lines[j].startswith("```"):
                j += 1
            out.append((m.group(1), "\n".join(lines[i + 1 : j]), i + 1))
            i = j
        i += 1
    return out


# what C libraries write on standard output by themselves (pybullet's URDF loader, the seed 003 tutorial)
NOISE = re.compile(r"^(b3Warning\[|urdfdom: )")


def norm(text: str) -> list:
    lines = text.strip("\n").splitlines()
    return [TIME.sub("<time>", line.rstrip()) for line in lines if not NOISE.match(line)]


def shell_steps(body: str):
    """[(command, expected output lines)] of a "$ " block (a trailing "# ..." is a comment)."""
    steps = []
    for line in body.splitlines():
        if line.startswith("$ "):
            steps.append([line[2:], []])
        elif steps:
            steps[-1][1].append(line)
    return [(cmd, "\n".join(exp)) for cmd, exp in steps]


@pytest.fixture(scope="module")
def workdir(tmp_path_factory):
    d = tmp_path_factory.mktemp("readme")
    (d / "bench").symlink_to(README.parent / "bench")  # README's commands run from the repository's root
    return d


def _env():
    env = dict(os.environ)
    env["PATH"] = os.path.dirname(sys.executable) + os.pathsep + env.get("PATH", "")
    env["MPLBACKEND"] = "Agg"
    return env


def run_markdown(path: Path, workdir: Path) -> int:
    """Run every block of the Markdown file ``path`` in ``workdir`` as the module docstring says (README.md and
    the docs/tutorials pages, tests/python/test_docs.py); asserts what each prints; returns how many ran."""
    bs = blocks(path.read_text())
    ran = 0
    for k, (lang, body, line) in enumerate(bs):
        nxt = bs[k + 1] if k + 1 < len(bs) else None
        expected = nxt[1] if nxt and nxt[0] == "" and not nxt[1].startswith(("$ ", ">>>")) else None
        where = f"{path.name} line {line}"
        if lang == "bash":
            if "hmmotion quickstart" in body and expected is not None:
                r = subprocess.run(["hmmotion", "quickstart"], cwd=workdir, env=_env(), capture_output=True, text=True)
                assert r.returncode == 0, f"{where}: {r.stderr}"
                assert norm(r.stdout) == norm(expected), where
                ran += 1
            continue
        if lang == "python":
            r = subprocess.run(
                [sys.executable, "-c", body], cwd=workdir, env=_env(), capture_output=True, text=True, timeout=600
            )
            assert r.returncode == 0, f"{where}: {r.stderr[-2000:]}"
            if expected is not None:
                assert norm(r.stdout) == norm(expected), where
            ran += 1
        elif lang == "" and body.startswith("$ "):
            for cmd, exp in shell_steps(body):
                if "build/release/" in cmd:
                    build = os.environ.get("HMMOTION_BUILD_DIR")
                    if not build:
                        continue  # the C++ demo: tools/test.sh sets HMMOTION_BUILD_DIR
                    cmd = cmd.replace("build/release", build)
                r = subprocess.run(
                    ["bash", "-c", f"set -o pipefail; {cmd}"], cwd=workdir, env=_env(), capture_output=True, text=True
                )
                assert r.returncode == 0, f"{where}: `{cmd}`: {r.stderr[-2000:]}"
                if exp.strip():
                    assert norm(r.stdout) == norm(exp), f"{where}: `{cmd}`"
                ran += 1
        elif lang == "" and body.startswith(">>>"):
            test = doctest.DocTestParser().get_doctest(body, {}, where, str(path), line)
            runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
            cwd = os.getcwd()
            os.chdir(workdir)
            try:
                runner.run(test)
            finally:
                os.chdir(cwd)
            assert runner.failures == 0, f"{where}: {runner.failures} doctest failures (see the output above)"
            ran += 1
    return ran


def test_readme_blocks_run_and_print_what_readme_shows(workdir):
    assert len(blocks(README.read_text())) > 10
    assert run_markdown(README, workdir) >= 20
