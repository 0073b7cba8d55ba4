"""The README's example runs and says what it claims."""

import re
from pathlib import Path

import numpy as np

README = Path(__file__).resolve().parents[1] / "README.md"


def test_readme_example_runs_and_its_comments_hold(capsys):
    text = README.read_text()
    code = re.search(r"```python\n(.*?)```", text, re.S).group(1)
    exec(compile(code, "README.md", "exec"), {})
    out = [
        np.array(s.replace("[", " ").replace("]", " ").split(), float)
        for s in capsys.readouterr().out.strip().splitlines()
    ]
    assert out[0].max() < 1e-9  # corrected is exact
    assert np.all((out[1] > 400) & (out[1] < 520))  # "~460 mm"
    assert np.all((out[2] > 2) & (out[2] < 4))  # "~3 mm"


def test_readme_shows_the_two_commands():
    text = README.read_text()
    assert "make report" in text and "make test" in text
