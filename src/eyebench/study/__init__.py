"""The Monte-Carlo study: plan, seeds, tidy results, statistics, tables, figures, findings.

Study contract. A study is a module ``eyebench.study.<name>`` (:data:`plan.MC_STUDIES`:
``eye_in_hand``, ``dlt``, ``locate``, ``triangulation``) exposing ``run_chunk(config, sweep, x,
chunk, n_trials, rng) -> pandas.DataFrame``, where ``config`` is that study's config section,
``sweep`` the swept parameter and ``x`` its value (the others at the section's ``nominal``). The
frame is tidy (:data:`tidy.COLUMNS`): ``study, sweep, x, method, variant, chunk, trial, metric,
value, failed, reason``, ``trial`` the global index ``chunk * ceil(trials / chunks) + i``; a
failure is a row with ``failed=True``, ``value=NaN`` and a reason. The job's generator is
``default_rng(seeds.job_seed(base_seed, study, sweep, x, chunk))``.

Modules: :mod:`~eyebench.study.plan` (jobs, paths, targets), :mod:`~eyebench.study.seeds`,
:mod:`~eyebench.study.tidy` (contract, atomic I/O, provenance), :mod:`~eyebench.study.stats`,
:mod:`~eyebench.study.runner`, the studies, :mod:`~eyebench.study.psi_map`,
:mod:`~eyebench.study.aggregate`, :mod:`~eyebench.study.figures`, :mod:`~eyebench.study.findings`.
"""
