"""The plan of the experiment: which jobs exist, their files, trial counts and seeds.

The Snakemake workflow (``workflow/rules/common.smk``) calls these helpers; they live here so
that they can be imported and tested. A Monte-Carlo job is one ``(study, sweep, x, chunk)`` of a
study of :mod:`eyebench.study.registry`; its file is :func:`chunk_path` and its seed
:func:`eyebench.study.seeds.job_seed`. Every list of studies comes from the registry.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path

from eyebench._code import code_sha256
from eyebench.study import registry
from eyebench.study.seeds import canonical_x, job_seed
from eyebench.study.tidy import damaged, discard_damaged

#: Monte-Carlo studies, in report order (from :mod:`eyebench.study.registry`).
MC_STUDIES = tuple(s.name for s in registry.monte_carlo_studies())


@dataclass(frozen=True)
class Job:
    """One Monte-Carlo chunk job."""

    study: str
    sweep: str
    x: float
    chunk: int
    n_trials: int
    first_trial: int
    seed: int

    @property
    def path(self) -> str:
        return chunk_path(self.study, self.sweep, self.x, self.chunk)


def chunk_code_modules(study: str) -> tuple[str, ...]:
    """The modules whose code computes a chunk of ``study``: the study and the job runner.

    Their hash, with every eyebench module they import (:func:`eyebench._code.code_sha256`), is
    the ``code_sha256`` of the chunk's provenance (:attr:`eyebench.study.registry.Study.code`).
    """
    if study not in MC_STUDIES:
        raise ValueError(f"study: expected one of {list(MC_STUDIES)}, got {study!r}")
    return registry.study(study).code


def chunk_code_sha256(study: str) -> str:
    """The ``code_sha256`` a chunk of ``study`` computed by the current code carries."""
    return code_sha256(chunk_code_modules(study))


def code_version(module: str) -> str:
    """The hash of the eyebench code a workflow script runs (:func:`eyebench._code.code_sha256`).

    Every rule passes it as a parameter (``params: code=...``), so that Snakemake's ``params``
    rerun trigger reruns the rule when that code changes (its ``code`` trigger sees only the
    rule and its script, not the eyebench modules the script imports), and ``snakemake -n``
    shows those jobs. A docstring or comment edit changes no hash.
    """
    return code_sha256(module)


def chunk_path(study: str, sweep: str, x: float, chunk: int) -> str:
    """``results/raw/<study>/<sweep>/<x>/chunk<k>.parquet`` with ``x`` in canonical text."""
    return f"results/raw/{study}/{sweep}/{canonical_x(x)}/chunk{int(chunk)}.parquet"


def trials_per_chunk(section: Mapping) -> int:
    """Trials in every chunk but possibly the last: ``ceil(trials / chunks)``."""
    return math.ceil(int(section["trials"]) / int(section["chunks"]))


def chunk_trials(section: Mapping, chunk: int) -> tuple[int, int]:
    """``(first_trial, n_trials)`` of chunk ``chunk`` of a study section.

    Parameters
    ----------
    section : mapping
        The study's config section (``trials``, ``chunks``).
    chunk : int
        Chunk index in ``[0, chunks)``.

    Returns
    -------
    tuple of int
    """
    trials, chunks = int(section["trials"]), int(section["chunks"])
    if not 0 <= chunk < chunks:
        raise ValueError(f"chunk: expected an index in [0, {chunks}), got {chunk}")
    tpc = trials_per_chunk(section)
    first = chunk * tpc
    return first, max(0, min(tpc, trials - first))


def jobs(config: Mapping, study: str | None = None) -> list[Job]:
    """All Monte-Carlo jobs of the config (or of one study).

    Parameters
    ----------
    config : mapping
        The validated experiment config.
    study : str or None
        Restrict to one study.

    Returns
    -------
    list of Job
    """
    out = []
    for name in MC_STUDIES if study is None else (study,):
        section = config[name]
        for sweep, values in section["sweeps"].items():
            for x in values:
                for chunk in range(int(section["chunks"])):
                    first, n = chunk_trials(section, chunk)
                    if n == 0:
                        continue
                    seed = job_seed(int(config["base_seed"]), name, sweep, float(x), chunk)
                    out.append(Job(name, sweep, float(x), chunk, n, first, seed))
    return out


def find_job(config: Mapping, study: str, sweep: str, x: str | float, chunk: int | str) -> Job:
    """The job with this identity (``x`` as text or float), or ValueError."""
    xc = canonical_x(float(x))
    for job in jobs(config, study):
        if job.sweep == sweep and canonical_x(job.x) == xc and job.chunk == int(chunk):
            return job
    raise ValueError(f"no job {study}/{sweep}/{x}/chunk{chunk} in the config")


def final_targets(config: Mapping) -> list[str]:
    """Every file the workflow's ``rule all`` asks for, from the registry.

    Per Monte-Carlo study its tidy table, summary table and figures; per table study its
    outputs; then the headline, the verdict and ranking pages (:mod:`eyebench.study.glance`),
    the 3D scene figure and the findings. The printed-vs-corrected
    figure needs the eye-in-hand ``lens_distance_mm`` sweep and the hand-eye error budget the
    handeye ``budget`` sweep; without them they are not asked for.
    """
    targets = []
    for study in registry.STUDIES:
        if study.monte_carlo:
            targets += [study.tidy_path, study.table_path, f"results/tables/{study.name}.html"]
            if study.figures is not None:
                targets.append(study.figure_dir)
        else:
            targets += list(study.outputs.values())
    targets += [
        "results/tables/headline.csv",
        "results/tables/headline.html",
        "results/tables/verdicts.csv",
        "results/tables/verdicts.html",
        "results/tables/ranking.csv",
        "results/tables/ranking.html",
        "results/figures/scene3d.png",
        "results/findings.rst",
        "results/findings.html",
    ]
    if "lens_distance_mm" in config["eye_in_hand"]["sweeps"]:
        targets.append("results/figures/printed_vs_corrected.png")
    if "budget" in config["handeye"]["sweeps"]:
        targets += budget_files()
    targets.append("results/figures/psi_map.png")
    return targets


def budget_files() -> list[str]:
    """The hand-eye error budget's files (table, page, figure)."""
    return [
        "results/tables/handeye_budget.csv",
        "results/tables/handeye_budget.html",
        "results/figures/handeye_budget.png",
    ]


def findings_tables(config: Mapping) -> dict[str, str]:
    """Name -> path of the tables the findings read besides the summaries (those this config
    builds: no budget table without the ``budget`` sweep)."""
    paths = registry.table_paths()
    if "budget" not in config["handeye"]["sweeps"]:
        paths.pop("handeye_budget")
    return paths


def replace_sweeps(config: dict, user_configs: list[Mapping]) -> list[str]:
    """Make the sweeps a user's config lists for a study the only sweeps of that study.

    Snakemake merges the config files given with ``--configfile`` over the workflow's
    ``configs/default.yaml`` key by key, so a sweep deleted from a copy of the default config
    would still run. For each study whose ``sweeps`` a user config lists (the last such file
    wins), this replaces the merged sweeps with exactly those. Every other key keeps Snakemake's
    merge (a user config may set just ``trials``).

    Parameters
    ----------
    config : dict
        The merged config; edited in place.
    user_configs : list of mapping
        The contents of the ``--configfile`` files, in command-line order.

    Returns
    -------
    list of str
        One message per study whose default sweeps were dropped, naming them.
    """
    notes = []
    for name in MC_STUDIES:
        listed = [c[name].get("sweeps") for c in user_configs if isinstance(c.get(name), Mapping)]
        listed = [s for s in listed if isinstance(s, Mapping)]
        section = config.get(name)
        if (
            not listed
            or not isinstance(section, dict)
            or not isinstance(section.get("sweeps"), dict)
        ):
            continue
        dropped = [s for s in section["sweeps"] if s not in listed[-1]]
        section["sweeps"] = {k: v for k, v in section["sweeps"].items() if k in listed[-1]}
        if dropped:
            notes.append(
                f"{name}: the config file lists sweeps {sorted(listed[-1])}; not running the "
                f"default sweeps {sorted(dropped)}"
            )
    return notes


def _key_path(keys: tuple) -> str:
    """``("dlt", "sweeps", 0)`` -> ``config['dlt']['sweeps'][0]`` (jsonschema's notation)."""
    return "config" + "".join(f"[{k!r}]" for k in keys)


def _numbers(node: object, keys: tuple = ()) -> Iterator[tuple[tuple, float]]:
    """Every (key path, value) of a float in a nested config."""
    if isinstance(node, Mapping):
        for k, v in node.items():
            yield from _numbers(v, (*keys, k))
    elif isinstance(node, list | tuple):
        for i, v in enumerate(node):
            yield from _numbers(v, (*keys, i))
    elif isinstance(node, float):
        yield keys, node


def config_problems(config: Mapping) -> list[str]:
    """What is wrong with a schema-valid config that its JSON schema cannot express.

    - a NaN or infinite number anywhere (JSON schema bounds let NaN through: every comparison
      with NaN is false);
    - more chunks than trials in a study (chunks without trials);
    - a study without sweeps;
    - a headline condition whose sweep is not one of the study's sweeps, or whose ``x`` is not
      one of that sweep's values.

    Parameters
    ----------
    config : mapping
        The experiment config, already valid against ``workflow/schemas/config.schema.yaml``.

    Returns
    -------
    list of str
        One message per problem, each naming the key path and the allowed values; empty if
        the config is fine.
    """
    problems = [
        f"{_key_path(keys)}: {value!r} is not finite; expected a finite number"
        for keys, value in _numbers(config)
        if not math.isfinite(value)
    ]
    for name in MC_STUDIES:
        section = config.get(name)
        if not isinstance(section, Mapping):
            continue
        trials, chunks = section.get("trials"), section.get("chunks")
        if isinstance(trials, int) and isinstance(chunks, int) and chunks > trials:
            problems.append(
                f"{_key_path((name, 'chunks'))}: {chunks} chunks for {trials} trials "
                f"({_key_path((name, 'trials'))}); expected chunks between 1 and {trials}"
            )
        sweeps = section.get("sweeps") or {}
        if not sweeps:
            problems.append(f"{_key_path((name, 'sweeps'))}: no sweep; expected at least one")
        head = section.get("headline") or {}
        if "sweep" not in head:
            continue
        if head["sweep"] not in sweeps:
            problems.append(
                f"{_key_path((name, 'headline', 'sweep'))}: {head['sweep']!r} is not one of the "
                f"study's sweeps {sorted(sweeps)}"
            )
            continue
        values = sweeps[head["sweep"]]
        x = head.get("x")
        allowed = {canonical_x(float(v)) for v in values if math.isfinite(v)}
        if isinstance(x, int | float) and math.isfinite(x) and canonical_x(float(x)) not in allowed:
            problems.append(
                f"{_key_path((name, 'headline', 'x'))}: {x!r} is not one of the values of sweep "
                f"{head['sweep']!r}: {list(values)}"
            )
    return problems


def check_config(config: Mapping) -> None:
    """Raise ``ValueError`` listing :func:`config_problems` of the config, if any.

    The workflow calls it right after the JSON-schema validation, before any job runs.

    Parameters
    ----------
    config : mapping
        The experiment config, already valid against the schema.
    """
    problems = config_problems(config)
    if problems:
        raise ValueError("invalid config:\n  " + "\n  ".join(problems))


def unknown_keys(config: Mapping, schema: Mapping) -> list[str]:
    """Messages for the keys of ``config`` that ``schema`` does not allow, with the allowed keys.

    Follows the ``properties`` of objects with ``additionalProperties: false``. The schema
    validator names the unexpected key; this adds the list of keys that would have been
    accepted (typically a typo's intended key).

    Parameters
    ----------
    config : mapping
        The experiment config.
    schema : mapping
        The JSON schema (``workflow/schemas/config.schema.yaml``).

    Returns
    -------
    list of str
    """

    def walk(node: object, sub: Mapping, keys: tuple) -> Iterator[str]:
        if not isinstance(node, Mapping) or not isinstance(sub, Mapping):
            return
        props = sub.get("properties", {})
        if sub.get("additionalProperties", True) is False:
            for key in node:
                if key not in props:
                    yield (
                        f"{_key_path(keys)}: unknown key {key!r}; allowed keys: "
                        + ", ".join(sorted(props))
                    )
        for key, value in node.items():
            if key in props:
                yield from walk(value, props[key], (*keys, key))

    return list(walk(config, schema, ()))


def intermediate_files(config: Mapping) -> list[str]:
    """The checksummed intermediate files of the config: every chunk, tidy and summary table,
    and the checksummed outputs of the table studies."""
    out = [job.path for job in jobs(config)]
    for name in MC_STUDIES:
        out += [
            f"results/tidy/{name}.parquet",
            f"results/tables/{name}.csv",
            f"results/tables/{name}.parquet",
        ]
    for study in registry.table_studies():
        out += [p for p in study.outputs.values() if f"{p}.sha256" in study.outputs.values()]
    return out


def damaged_intermediates(config: Mapping) -> list[tuple[str, str]]:
    """``(path, problem)`` of every existing file of :func:`intermediate_files` that fails its
    checksum (:func:`eyebench.study.tidy.damaged`: truncated, corrupt or without its checksum
    file). Reads the files; changes nothing (the workflow lists them while it is read)."""
    return damaged(intermediate_files(config))


def checksummed_files(results: str | Path = "results") -> list[str]:
    """Every file under ``results`` that has (or must have) a checksum file, whatever the config.

    The chunks ``raw/<study>/<sweep>/<x>/chunk<k>.parquet``, the tidy tables and the psi map
    ``tidy/*.parquet``, the real eye-in-hand study's fold file ``tidy/*.npz`` and the summary
    tables ``tables/<study>.parquet`` with their CSV.
    """
    root = Path(results)
    out = sorted(root.glob("raw/*/*/*/chunk*.parquet")) + sorted(root.glob("tidy/*.parquet"))
    out += sorted(root.glob("tidy/*.npz"))
    for summary in sorted(root.glob("tables/*.parquet")):
        out += [summary, summary.with_suffix(".csv")]
    return [str(p) for p in out]


def repair(results: str | Path = "results") -> list[tuple[str, str]]:
    """Delete every damaged file of :func:`checksummed_files`, so that the next run rebuilds it.

    :func:`eyebench.study.tidy.discard_damaged`: the checksum file of a deleted file says
    ``damaged: <problem>``, which makes the rules reading it rerun. ``make report`` runs this
    (``python -m eyebench.workflow repair``) before Snakemake; Snakemake itself, while it reads
    the workflow, only lists the damaged files.

    Returns
    -------
    list of (str, str)
        ``(path, problem)`` of every deleted file.
    """
    return discard_damaged(checksummed_files(results))
