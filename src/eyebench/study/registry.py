"""The registry of studies: one :class:`Study` entry per study, the only list of studies.

Every list of studies, targets and rules is read from :data:`STUDIES` (the plan, the workflow's
rules and targets, the tables, figures, findings and the tests). An entry names its code by
dotted reference (``"module:function"``) and imports it only when called, so reading the
registry (the workflow does, while Snakemake builds its DAG) costs no import of numpy, pandas
or OpenCV, and a chunk job imports its own study's modules only.

Two kinds of study:

``monte_carlo``
    Seeded Monte-Carlo trials over the sweeps of the config section of the same name
    (``trials``, ``chunks``, ``nominal``, ``sweeps``, ``headline``, optional ``methods``). Its
    module defines ``METHOD_LABELS`` (what ``methods`` may select), ``METRICS``,
    ``run_rows(section, sweep, x, chunk, n_trials, rng) -> eyebench.study._common.Rows`` (the
    condition from :func:`eyebench.study._common.condition`; tidy rows,
    :data:`eyebench.study.tidy.COLUMNS`; a failure is a row with ``failed=True``, ``value=NaN``
    and its reason, :func:`eyebench.study._common.failure_reason` or the method's own
    exception via :func:`eyebench.study._common.trial_reasons`) and ``run_chunk``, the same
    as a pandas frame (``run_rows(...).frame()``). The module imports no pandas at module
    level, so that a chunk job does not pay for it. One job per
    ``(sweep, x, chunk)`` writes ``results/raw/<study>/<sweep>/<x>/chunk<k>.parquet``;
    the merge writes ``results/tidy/<study>.parquet``; :attr:`Study.summary` (by default the
    bootstrap summary :func:`eyebench.study.aggregate.summarize_tidy`) writes
    ``results/tables/<study>.csv``; :attr:`Study.figures` draws ``results/figures/<study>/``
    from that table; :attr:`Study.findings` writes its section of the findings.
``table``
    One deterministic job (real data, a noise-free map): ``run_table(section, outputs)`` of its
    module writes the files :attr:`Study.outputs` (``outputs`` maps each name to its path) and
    whatever it computes (calibrations included) goes into those tables, so that findings only
    read them. ``section`` is the config section of the study's name, or ``{}``. A study that
    reads files (a data set) names them by :attr:`Study.inputs`, ``inputs(config) -> list of
    paths``: they are its job's input (a change of them, or of their list, reruns it), and the
    function raises ValueError for a directory that is not a data set, before any job runs. An
    output ending in ``.png`` is a figure of the report (caption ``report/<name>_figure.rst``).
    A study that reuses what another table study computed names those files by
    :attr:`Study.reads` (name -> path, each an output of that study with its checksum file):
    its rule lists them and their checksum files as inputs (so Snakemake runs the other study
    first, and a rebuilt or repaired file reruns this one) and passes them to its
    ``run_table(section, outputs, config, reads)``, which verifies them on read.

Findings functions take a :class:`eyebench.study.findings.FindingsInput` (the study's summary
table, its config section and the tables named in :attr:`Study.findings_tables`) and return
one sentence per finding, every number read from the tables and every judgement made against a
named module-level threshold.

How to add a study
------------------
1. Write ``eyebench/study/<name>.py``: for ``monte_carlo`` the names above (draw scenes
   with builders in :mod:`eyebench.scenes`, run methods from the domain packages, return tidy
   rows); for ``table`` a ``run_table``.
2. Add one :class:`Study` entry to :data:`STUDIES` below (its position is the report order).
3. Add its config section to ``configs/default.yaml``, ``configs/smoke.yaml`` and
   ``workflow/schemas/config.schema.yaml`` (``methods`` enum = its ``METHOD_LABELS``; a table
   study without parameters needs no section), its findings function to
   :mod:`eyebench.study.findings` (and figures, if not the generic sweep figures), a style in
   :data:`eyebench.study.figures.METHOD_STYLE` for every new method label, and a caption
   ``report/<name>.rst`` for a table study.
Nothing else lists studies: the workflow's targets, rules and wildcards follow the registry.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any, Literal

__all__ = [
    "STUDIES",
    "Study",
    "monte_carlo_studies",
    "names",
    "resolve",
    "study",
    "table_studies",
]

SUMMARY = "eyebench.study.aggregate:summarize_tidy"
SWEEP_FIGURES = "eyebench.study.figures:sweep_figures"
READABLE = "eyebench.study.aggregate:readable"


def resolve(ref: str) -> Callable[..., Any]:
    """The object a ``"module:attribute"`` reference names (imports the module)."""
    module, _, attr = ref.partition(":")
    if not attr:
        raise ValueError(f"reference: expected 'module:attribute', got {ref!r}")
    return getattr(importlib.import_module(module), attr)


@dataclass(frozen=True)
class Study:
    """One registered study (see the module docstring for the contract).

    Attributes
    ----------
    name : str
        Identifier: config section, file names, the ``study`` column.
    title : str
        Title of its figures and tables.
    section : str
        Heading of its section of the findings.
    kind : {"monte_carlo", "table"}
    module : str
        Its module (``run_chunk`` or ``run_table``, ``METHOD_LABELS``, ``METRICS``).
    summary : str or None
        ``summary(tidy, n_boot, level, base_seed) -> DataFrame`` (monte_carlo).
    figures : str or None
        ``figures(summary_csv, sweeps, out_dir)`` drawing ``<out_dir>/<sweep>.png``.
    findings : str or None
        ``findings(FindingsInput) -> list[str]``.
    findings_tables : tuple of str
        Names of the other tables its findings read (keys of :func:`table_paths`).
    outputs : mapping of str to str
        table kind: name -> path of every file its job writes.
    inputs : str or None
        table kind: ``inputs(config) -> list[str]``, the files its job reads (None: none).
    reads : mapping of str to str
        table kind: name -> path of another table study's output that its job reads
        (passed to ``run_table`` as ``reads``; each must have its checksum file among that
        study's outputs).
    readable : str
        ``readable(summary) -> DataFrame``, the display version of its summary for the HTML
        page (monte_carlo; by default that of the bootstrap summary).
    table_note : str or None
        The note above its HTML table (None: the bootstrap summary's).
    in_headline : bool
        Whether its summary joins the headline table (which shows the bootstrap summary's
        columns, so a study with another summary stays out).
    """

    name: str
    title: str
    section: str
    kind: Literal["monte_carlo", "table"]
    module: str
    summary: str | None = SUMMARY
    figures: str | None = SWEEP_FIGURES
    findings: str | None = None
    findings_tables: tuple[str, ...] = ()
    outputs: Mapping[str, str] = field(default_factory=dict)
    inputs: str | None = None
    reads: Mapping[str, str] = field(default_factory=dict)
    readable: str = READABLE
    table_note: str | None = None
    in_headline: bool = True

    def __post_init__(self) -> None:
        if self.kind not in ("monte_carlo", "table"):
            raise ValueError(
                f"{self.name}: kind must be 'monte_carlo' or 'table', not {self.kind!r}"
            )
        if self.kind == "table" and not self.outputs:
            raise ValueError(f"{self.name}: a table study names the files its job writes")

    @property
    def monte_carlo(self) -> bool:
        return self.kind == "monte_carlo"

    @property
    def code(self) -> tuple[str, ...]:
        """The modules whose code (with what they import) computes its raw results."""
        if self.monte_carlo:
            return (self.module, "eyebench.study.runner")
        return (self.module,)

    def _module(self):
        return importlib.import_module(self.module)

    @property
    def method_labels(self) -> tuple[str, ...]:
        """What the config's ``methods`` may select (the module's ``METHOD_LABELS``)."""
        return tuple(getattr(self._module(), "METHOD_LABELS", ()))

    @property
    def metrics(self) -> tuple[str, ...]:
        """The metrics of its tidy rows (the module's ``METRICS``)."""
        return tuple(getattr(self._module(), "METRICS", ()))

    def run_rows(self, section: Mapping, sweep: str, x: float, chunk: int, n_trials: int, rng):
        """The module's ``run_rows`` (monte_carlo): a :class:`~eyebench.study._common.Rows`."""
        return self._module().run_rows(section, sweep, x, chunk, n_trials, rng)

    def run_chunk(self, section: Mapping, sweep: str, x: float, chunk: int, n_trials: int, rng):
        """The module's ``run_chunk`` (monte_carlo): the rows as a tidy pandas frame."""
        return self._module().run_chunk(section, sweep, x, chunk, n_trials, rng)

    def run_table(
        self,
        section: Mapping,
        outputs: Mapping[str, str],
        config: Mapping,
        reads: Mapping[str, str] | None = None,
    ):
        """The module's ``run_table`` (table); ``reads`` (by default :attr:`reads`) goes to a
        study that names files it reads."""
        if not self.reads:
            return self._module().run_table(section, outputs, config)
        reads = dict(self.reads if reads is None else reads)
        return self._module().run_table(section, outputs, config, reads=reads)

    def read_files(self) -> dict[str, str]:
        """:attr:`reads` and their checksum files (``<name>_sha256``), the rule's named inputs."""
        out = {}
        for key, path in self.reads.items():
            out[key] = path
            out[f"{key}_sha256"] = f"{path}.sha256"
        return out

    def input_files(self, config: Mapping) -> list[str]:
        """The files its job reads (table), from :attr:`inputs`; ``[]`` if it names none."""
        return [] if self.inputs is None else list(resolve(self.inputs)(config))

    def summarize(self, tidy, n_boot: int, level: float, base_seed: int):
        return resolve(self.summary)(tidy, n_boot, level, base_seed)

    def draw_figures(self, summary_csv, sweeps, out_dir) -> None:
        resolve(self.figures)(summary_csv, sweeps, out_dir)

    def find(self, inputs) -> list[str]:
        return resolve(self.findings)(inputs)

    def display(self, summary):
        """The display version of a summary (:attr:`readable`)."""
        return resolve(self.readable)(summary)

    # paths of its files (monte_carlo)
    @property
    def tidy_path(self) -> str:
        return f"results/tidy/{self.name}.parquet"

    @property
    def table_path(self) -> str:
        return f"results/tables/{self.name}.csv"

    @property
    def figure_dir(self) -> str:
        return f"results/figures/{self.name}"


#: Every study, in report order. One entry per study.
STUDIES: tuple[Study, ...] = (
    Study(
        "eye_in_hand",
        title="Eye-in-hand, planar seam",
        section="Eye-in-hand (section 2)",
        kind="monte_carlo",
        module="eyebench.study.eye_in_hand",
        findings="eyebench.study.findings:eye_in_hand_findings",
        findings_tables=("psi_map",),
    ),
    Study(
        "dlt",
        title="Fixed camera: calibration",
        section="Fixed camera: calibration (section 3.1)",
        kind="monte_carlo",
        module="eyebench.study.dlt",
        findings="eyebench.study.findings:dlt_findings",
    ),
    Study(
        "locate",
        title="Fixed camera: one image, z known",
        section="Fixed camera: one image, one known coordinate (section 3.2)",
        kind="monte_carlo",
        module="eyebench.study.locate",
        findings="eyebench.study.findings:locate_findings",
    ),
    Study(
        "triangulation",
        title="Two-camera triangulation",
        section="Fixed cameras: two-image triangulation (section 3.2, eq. 3-2)",
        kind="monte_carlo",
        module="eyebench.study.triangulation",
        findings="eyebench.study.findings:triangulation_findings",
    ),
    Study(
        "handeye",
        title="Eye-in-hand after hand-eye calibration",
        section="Eye-in-hand end to end (hand-eye calibration)",
        kind="monte_carlo",
        module="eyebench.study.handeye",
        figures="eyebench.study.figures:handeye_figures",
        findings="eyebench.study.findings:handeye_findings",
        findings_tables=("handeye_budget",),
    ),
    Study(
        "uncertainty",
        title="Do the error bars tell the truth?",
        section="Error bars against their Monte-Carlo spread (issue 14)",
        kind="monte_carlo",
        module="eyebench.study.uncertainty",
        summary="eyebench.study.uncertainty:summarize",
        figures="eyebench.study.uncertainty:figures",
        findings="eyebench.study.uncertainty:findings",
        readable="eyebench.study.uncertainty:readable",
        table_note=(
            "Per sweep point, estimator/prediction and quantity: the predicted and the "
            "Monte-Carlo major sqrt-eigenvalue (median over the points), their ratio [its extremes "
            "over every point and axis], the largest major-axis angle, the coverage of the "
            "predicted 95 % region [95 % bootstrap interval over trials], the mean NEES / dof "
            "and the verdict."
        ),
        in_headline=False,
    ),
    Study(
        "uncertainty_real",
        title="Real rigs: held-out residuals against their error bars",
        section="Error bars on real data: held-out points of the real rigs (issue 14)",
        kind="table",
        module="eyebench.study.uncertainty_real",
        summary=None,
        figures=None,
        findings="eyebench.study.uncertainty:real_findings",
        findings_tables=("uncertainty_real",),
        inputs="eyebench.study.real_fixed_inputs:uncertainty_real_input_files",
        reads={"folds": "results/tidy/real_eye_in_hand_folds.npz"},
        outputs={
            "csv": "results/tables/uncertainty_real.csv",
            "csv_sha256": "results/tables/uncertainty_real.csv.sha256",
            "provenance": "results/tables/uncertainty_real.provenance.json",
            "html": "results/tables/uncertainty_real.html",
        },
    ),
    Study(
        "psi_map",
        title="Error of the psi = 0 simplification over the image",
        section="",
        kind="table",
        module="eyebench.study.psi_map",
        summary=None,
        figures=None,
        outputs={
            "parquet": "results/tidy/psi_map.parquet",
            "sha256": "results/tidy/psi_map.parquet.sha256",
            "csv": "results/tidy/psi_map.csv",
            "provenance": "results/tidy/psi_map.provenance.json",
        },
    ),
    Study(
        "zero_cases",
        title="The paper's zero cases against the ray's cut of the plane z = 0",
        section="",
        kind="table",
        module="eyebench.study.zero_cases",
        summary=None,
        figures=None,
        outputs={
            "csv": "results/tables/zero_cases.csv",
            "provenance": "results/tables/zero_cases.provenance.json",
            "html": "results/tables/zero_cases.html",
        },
    ),
    Study(
        "zhang",
        title="Zhang (1998) calibration data: real images",
        section="Real data: Zhang (1998)",
        kind="table",
        module="eyebench.study.zhang",
        summary=None,
        figures=None,
        findings="eyebench.study.findings:zhang_findings",
        findings_tables=("zhang", "zhang_dlt"),
        outputs={
            "csv": "results/tables/zhang.csv",
            "provenance": "results/tables/zhang.provenance.json",
            "html": "results/tables/zhang.html",
            "dlt": "results/tables/zhang_dlt.csv",
            "dlt_provenance": "results/tables/zhang_dlt.provenance.json",
        },
    ),
    Study(
        "real_eye_in_hand",
        title="Real eye-in-hand data: leave one view out",
        section="Real data: a camera on a robot's hand (section 2 on a real robot)",
        kind="table",
        module="eyebench.study.real_eye_in_hand",
        summary=None,
        figures=None,
        findings="eyebench.study.findings:real_eye_in_hand_findings",
        findings_tables=("real_eye_in_hand", "handeye_summary"),
        inputs="eyebench.study.real_eye_in_hand:input_files",
        outputs={
            "csv": "results/tables/real_eye_in_hand.csv",
            "csv_sha256": "results/tables/real_eye_in_hand.csv.sha256",
            "parquet": "results/tables/real_eye_in_hand.parquet",
            "parquet_sha256": "results/tables/real_eye_in_hand.parquet.sha256",
            "provenance": "results/tables/real_eye_in_hand.provenance.json",
            "html": "results/tables/real_eye_in_hand.html",
            "tidy": "results/tidy/real_eye_in_hand.parquet",
            "tidy_sha256": "results/tidy/real_eye_in_hand.parquet.sha256",
            "tidy_csv": "results/tidy/real_eye_in_hand.csv",
            "tidy_provenance": "results/tidy/real_eye_in_hand.provenance.json",
            "figure": "results/figures/real_eye_in_hand.png",
            "folds": "results/tidy/real_eye_in_hand_folds.npz",
            "folds_sha256": "results/tidy/real_eye_in_hand_folds.npz.sha256",
        },
    ),
    Study(
        "real_rig",
        title="Real rig: one image of a non-coplanar rig, held-out points",
        section="Real data: a fixed camera and a non-coplanar rig (section 3)",
        kind="table",
        module="eyebench.study.real_rig",
        summary=None,
        figures=None,
        findings="eyebench.study.real_fixed:real_rig_findings",
        findings_tables=("real_rig",),
        inputs="eyebench.study.real_fixed:rig_input_files",
        outputs={
            "csv": "results/tables/real_rig.csv",
            "csv_sha256": "results/tables/real_rig.csv.sha256",
            "parquet": "results/tables/real_rig.parquet",
            "parquet_sha256": "results/tables/real_rig.parquet.sha256",
            "provenance": "results/tables/real_rig.provenance.json",
            "html": "results/tables/real_rig.html",
            "tidy": "results/tidy/real_rig.parquet",
            "tidy_sha256": "results/tidy/real_rig.parquet.sha256",
            "tidy_csv": "results/tidy/real_rig.csv",
            "tidy_provenance": "results/tidy/real_rig.provenance.json",
            "figure": "results/figures/real_rig.png",
        },
    ),
    Study(
        "real_stereo",
        title="Real stereo pairs: held-out boards",
        section="Real data: two fixed cameras, chessboard pairs (section 3, eq. 3-2)",
        kind="table",
        module="eyebench.study.real_stereo",
        summary=None,
        figures=None,
        findings="eyebench.study.real_fixed:real_stereo_findings",
        findings_tables=("real_stereo",),
        inputs="eyebench.study.real_fixed:stereo_input_files",
        outputs={
            "csv": "results/tables/real_stereo.csv",
            "csv_sha256": "results/tables/real_stereo.csv.sha256",
            "parquet": "results/tables/real_stereo.parquet",
            "parquet_sha256": "results/tables/real_stereo.parquet.sha256",
            "provenance": "results/tables/real_stereo.provenance.json",
            "html": "results/tables/real_stereo.html",
            "tidy": "results/tidy/real_stereo.parquet",
            "tidy_sha256": "results/tidy/real_stereo.parquet.sha256",
            "tidy_csv": "results/tidy/real_stereo.csv",
            "tidy_provenance": "results/tidy/real_stereo.provenance.json",
            "figure": "results/figures/real_stereo.png",
        },
    ),
)

_BY_NAME = {s.name: s for s in STUDIES}
if len(_BY_NAME) != len(STUDIES):
    raise RuntimeError("registry: two studies share a name")


def _check_reads(studies: tuple[Study, ...]) -> None:
    """Every file a study reads is another study's output, with its checksum file."""
    outputs = {p for s in studies for p in s.outputs.values()}
    for s in studies:
        for path in s.reads.values():
            if path not in outputs or f"{path}.sha256" not in outputs:
                raise RuntimeError(
                    f"registry: {s.name} reads {path}, which no table study writes with its "
                    "checksum file"
                )


_check_reads(STUDIES)


def study(name: str) -> Study:
    """The registered study ``name`` (ValueError naming the registered ones)."""
    try:
        return _BY_NAME[name]
    except KeyError:
        raise ValueError(f"study: expected one of {list(_BY_NAME)}, got {name!r}") from None


def names() -> tuple[str, ...]:
    """Every study's name, in report order."""
    return tuple(_BY_NAME)


def monte_carlo_studies() -> tuple[Study, ...]:
    """The Monte-Carlo studies, in report order."""
    return tuple(s for s in STUDIES if s.monte_carlo)


def table_studies() -> tuple[Study, ...]:
    """The studies computed in one job, in report order."""
    return tuple(s for s in STUDIES if not s.monte_carlo)


def table_paths() -> dict[str, str]:
    """Name -> path of every table a findings function may read besides the summaries.

    The outputs of the table studies (``<study>`` for the first, ``<study>_<output>`` for the
    others that are tables), the hand-eye error budget and the hand-eye summary table
    (``handeye_summary``, which the real eye-in-hand findings compare with).
    """
    out = {}
    for s in table_studies():
        items = [(k, v) for k, v in s.outputs.items() if v.endswith((".csv", ".parquet"))]
        first = items[0][1]
        out[s.name] = first
        for key, path in items[1:]:
            if key not in ("csv", "parquet") and path != first:
                out[f"{s.name}_{key}"] = path
    out["handeye_budget"] = "results/tables/handeye_budget.csv"
    out["handeye_summary"] = study("handeye").table_path
    return out
