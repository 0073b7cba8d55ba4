"""The one compiled part of eyebench: the small-call kernels of ``eyebench.paper._small``.

Everything else is configured in ``pyproject.toml``. The flags keep the results independent of
the CPU: ``-O2`` without ``-march`` or fast-math, and ``-ffp-contract=off`` so that the compiler
fuses no multiply-add (``docs/performance.md``). A failed compilation fails the install.
"""

from setuptools import Extension, setup

setup(
    ext_modules=[
        Extension(
            "eyebench.paper._small",
            sources=["src/eyebench/paper/_small.c"],
            extra_compile_args=["-O2", "-ffp-contract=off", "-fno-fast-math"],
            optional=False,
        )
    ]
)
