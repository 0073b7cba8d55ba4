"""The README's example runs and prints what its comments claim; its commands exist."""

import re
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"

# The claim of each printed line of the example (its comment) and the range the printed numbers
# must lie in. The example is noise-free, so the numbers are exact functions of the geometry
# (the same to ~1e-12 on every machine); the ranges say what the words mean:
# - "~1e-12 mm: exact": the corrected formula recovers the seam to rounding. Coordinates of
#   order 1e3 mm in float64 (eps 2.2e-16) through a few dozen operations give ~1e-12 mm; an
#   error of 1e-11 mm would no longer be rounding.
# - "~460 mm": each seam point's error within 5 % of 460 mm (the two points miss by 463 and
#   473 mm; the comment gives their common size).
# - "~3 mm": within half a unit of its one significant digit, 2.5 to 3.5 mm.
CLAIMS = {
    "~1e-12 mm: exact": (0.0, 1e-11),
    "~460 mm: the printed line misses": (460.0 * 0.95, 460.0 * 1.05),
    "~3 mm: the psi = 0 simplification": (2.5, 3.5),
}


def _example() -> tuple[str, list[str]]:
    """The README's Python example and the comments of its print lines, in order."""
    code = re.search(r"```python\n(.*?)```", README.read_text(), re.S).group(1)
    comments = re.findall(r"^print\(.*\)\s+#\s*(.*?)\s*$", code, flags=re.M)
    return code, comments


def test_readme_example_runs_and_its_comments_hold(capsys):
    code, comments = _example()
    assert comments == list(CLAIMS), "the README's claims changed: update CLAIMS and check them"
    exec(compile(code, "README.md", "exec"), {})
    lines = capsys.readouterr().out.strip().splitlines()
    assert len(lines) == len(CLAIMS)
    for line, (claim, (lo, hi)) in zip(lines, CLAIMS.items(), strict=True):
        values = np.array(line.replace("[", " ").replace("]", " ").split(), float)
        assert values.size in (1, 2), line  # the max error, or one error per seam point
        assert np.all((values >= lo) & (values <= hi)), f"{claim!r}: printed {values}"


def test_the_readme_commands_are_make_targets_that_do_what_it_says():
    text = README.read_text()
    makefile = (ROOT / "Makefile").read_text()
    targets = set(re.findall(r"^([a-z][a-z-]*):", makefile, flags=re.M))
    used = set(re.findall(r"`make ([a-z]+)", text)) | set(re.findall(r"^make ([a-z]+)", text, re.M))
    assert {"report", "test"} <= used
    assert used <= targets, f"the README names make targets the Makefile lacks: {used - targets}"

    def recipe(target: str) -> str:
        return re.search(rf"^{target}:.*\n((?:\t.*\n)+)", makefile, flags=re.M).group(1)

    assert "snakemake --configfile $(CONFIG)" in recipe("report")
    assert "--report results/report.html" in recipe("report")  # "writes results/report.html"
    assert "-m pytest" in recipe("test")  # "the whole test suite": no -k, -m or path selection
    assert not re.search(r"pytest.*(\s-k\s|\s-m\s|tests/)", recipe("test"))
