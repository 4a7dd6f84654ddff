"""docs/python.md's array example runs and ranks as it says."""

import contextlib
import io
import re

from conftest import REPO


def python_blocks():
    text = (REPO / "docs" / "python.md").read_text()
    return re.findall(r"```python\n(.*?)```", text, flags=re.S)


def test_the_array_example_runs():
    example = python_blocks()[0]
    assert len(example.strip().splitlines()) <= 20
    out = io.StringIO()
    namespace = {}
    with contextlib.redirect_stdout(out):
        exec(compile(example, "docs/python.md", "exec"), namespace)
    lines = out.getvalue().splitlines()
    assert len(lines) == 3
    ranking = namespace["ranking"]
    assert len(ranking) == 16
    assert lines[0].startswith(ranking.ids[0] + " ")
    # Every view of this ring sees the points: every gain is positive.
    assert (ranking.gain > 0).all()
