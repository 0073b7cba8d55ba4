"""The study layer: registry, plan, seeds, tidy results, statistics, tables, figures, findings.

Every study is one entry of :mod:`~eyebench.study.registry` (its contract, and how to add a
study, are in that module's docstring). The frame of a Monte-Carlo chunk is tidy
(:data:`tidy.COLUMNS`): ``study, sweep, x, method, variant, chunk, trial, metric, value, failed,
reason``, ``trial`` the global index ``chunk * ceil(trials / chunks) + i``; a failure is a row
with ``failed=True``, ``value=NaN`` and a reason. The job's generator is
``default_rng(seeds.job_seed(base_seed, study, sweep, x, chunk))``.

Modules: :mod:`~eyebench.study.registry`, :mod:`~eyebench.study.plan` (jobs, paths, targets),
:mod:`~eyebench.study.seeds`, :mod:`~eyebench.study.tidy` (contract, atomic I/O, provenance),
:mod:`~eyebench.study.stats`, :mod:`~eyebench.study.runner`, the studies,
:mod:`~eyebench.study.aggregate`, :mod:`~eyebench.study.figures`,
:mod:`~eyebench.study.findings`, :mod:`~eyebench.study.workflow` (the Snakemake glue).
"""
