"""The documentation site builds from docs/ and the docstrings without a warning (mkdocs --strict)."""

import pathlib
import subprocess
import sys

ROOT = pathlib.Path(__file__).parent.parent


def test_the_docs_build_without_warnings(tmp_path):
    result = subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(tmp_path / "site")],
        cwd=ROOT,
        capture_output=True,
        text=True,
    )
    said = result.stdout + result.stderr
    assert result.returncode == 0 and "WARNING" not in said, said[-3000:]
    api = (tmp_path / "site" / "api" / "index.html").read_text()
    assert "from_config" in api and "SavedFileError" in api  # the reference is drawn from the docstrings
