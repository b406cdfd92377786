"""Every script in benchmarks/ imports and answers --help (a refactor of the package cannot break
one silently), and the index lists each."""

import pathlib
import subprocess
import sys

BENCHMARKS = pathlib.Path(__file__).parent.parent / "benchmarks"
SCRIPTS = sorted([*BENCHMARKS.glob("*.py"), *BENCHMARKS.glob("probes/*.py")])

# One process for all of them: each --help as `python SCRIPT --help` would run it, without paying
# for torch's import once per script.
RUN_EACH = """
import contextlib, io, runpy, sys
for path in sys.argv[1:]:
    sys.argv, sys.path[0], said = [path, "--help"], str(__import__("pathlib").Path(path).parent), io.StringIO()
    with contextlib.redirect_stdout(said):
        try:
            runpy.run_path(path, run_name="__main__")
            code = 0
        except SystemExit as stop:
            code = stop.code or 0
    assert code == 0 and "usage:" in said.getvalue(), (path, code, said.getvalue()[-500:])
    print("ok", path)
"""


def test_the_index_lists_every_script():
    index = (BENCHMARKS / "README.md").read_text()
    assert SCRIPTS and all(f"`{script.relative_to(BENCHMARKS).as_posix()}`" in index for script in SCRIPTS)


def test_every_script_answers_help():
    scripts = [str(script) for script in SCRIPTS]
    result = subprocess.run([sys.executable, "-c", RUN_EACH, *scripts], capture_output=True, text=True, cwd=BENCHMARKS.parent)
    assert result.returncode == 0, result.stderr[-3000:]
    assert result.stdout.count("ok ") == len(scripts)
