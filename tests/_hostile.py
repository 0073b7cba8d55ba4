"""Hypothesis strategies shared by the hostile-input tests (tests/test_hostile_*.py)."""

import numpy as np
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

elements = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(-1e3, 1e3),
    st.sampled_from([0.0, 1e-300, -1e-300, 1e300, -1e300, 5e-324]),
)


@st.composite
def arrays(draw, last: int, max_rows: int = 12):
    """Mostly (N, last) float arrays, sometimes other shapes, dtypes or plain junk."""
    kind = draw(
        st.sampled_from(["good", "good", "good", "shape", "int", "float32", "object", "empty"])
    )
    n = draw(st.integers(0, max_rows))
    if kind == "shape":
        shape = draw(hnp.array_shapes(min_dims=0, max_dims=3, max_side=5))
        return draw(hnp.arrays(np.float64, shape, elements=elements))
    if kind == "int":
        return draw(hnp.arrays(np.int64, (n, last), elements=st.integers(-(2**62), 2**62)))
    if kind == "float32":
        return draw(hnp.arrays(np.float32, (n, last), elements=st.floats(-1e4, 1e4, width=32)))
    if kind == "object":
        return np.array([[None] * last] * max(n, 1), dtype=object)
    if kind == "empty":
        return np.zeros((0, last))
    return draw(hnp.arrays(np.float64, (n, last), elements=elements))


def hostile_or(good, bad):
    """The good strategy three times in four, so that single hostile arguments dominate.

    (``st.one_of(good, good, good, bad)`` would not do: one_of drops repeated strategies.)
    """
    return st.integers(0, 3).flatmap(lambda i: good if i else bad)


junk = st.sampled_from([None, "abc", [1.0, "x"], [[1.0], [2.0, 3.0]], 1 + 2j, object()])
