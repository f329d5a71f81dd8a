"""The README's Python example runs and prints what it says."""

import contextlib
import io
import re

from conftest import ROOT


def test_the_readme_example_runs():
    text = (ROOT / "README.md").read_text()
    section = text[text.index("## From Python"):]
    code = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(code, "README.md", "exec"), {})
    assert out.getvalue().startswith("-0.3619047619")
