"""A bad config is refused before any job runs, with a message naming the key and what is allowed.

The workflow validates its config while Snakemake reads it (``validate_config`` in
``workflow/rules/common.smk``): the sweeps a ``--configfile`` lists replace the default ones
(:func:`eyebench.study.plan.replace_sweeps`), the JSON schema
(``workflow/schemas/config.schema.yaml``, via ``snakemake.utils.validate``, which also fills
in the defaults) with the allowed keys of an unknown one
(:func:`eyebench.study.plan.unknown_keys`), then what the schema cannot express
(:func:`eyebench.study.plan.check_config`). The cases are checked by calling those same
functions in this process, as the workflow calls them; two real dry runs (``snakemake -n``)
prove that the workflow does call them, and stops before any job, for a schema error and for
an error only ``check_config`` sees.
"""

import copy
import functools
import json
import subprocess
from pathlib import Path

import pytest
import yaml
from snakemake.exceptions import WorkflowError
from snakemake.utils import update_config, validate

from eyebench._workspace import PROJECT_ROOT, copy_workflow, snakemake_executable
from eyebench.study import plan

SCHEMA = PROJECT_ROOT / "workflow" / "schemas" / "config.schema.yaml"


@functools.cache
def _yaml(path: Path):
    return yaml.load(path.read_text(), Loader=yaml.CSafeLoader)


def _load(name: str) -> dict:
    return copy.deepcopy(_yaml(PROJECT_ROOT / "configs" / name) or {})


def allowed_keys(study: str) -> str:
    """The keys the schema allows in a study's section, as the message lists them."""
    return "allowed keys: " + ", ".join(sorted(_yaml(SCHEMA)["properties"][study]["properties"]))


def allowed_methods(study: str) -> str:
    """The schema's enum of a study's ``methods``, as jsonschema prints it."""
    return str(_yaml(SCHEMA)["properties"][study]["properties"]["methods"]["items"]["enum"])


@pytest.fixture(scope="module")
def schema(tmp_path_factory) -> str:
    """The schema converted to a JSON file: the same content (``validate`` reads either), but
    ``validate`` parses YAML with the pure-Python loader, 0.2 s a call."""
    path = tmp_path_factory.mktemp("schema") / "config.schema.json"
    path.write_text(json.dumps(_yaml(SCHEMA)))
    return str(path)


def workflow_config_error(schema: str, *user_configs: dict) -> str | None:
    """The error the workflow raises for ``configs/default.yaml`` with ``user_configs`` (the
    ``--configfile`` files, in order) merged over it, or None if the config is accepted.
    ``schema``: the path of the config schema.

    The steps and their order are those of ``validate_config`` in ``workflow/rules/common.smk``.
    Each user config goes through YAML, as a config file does (``nan``, ``inf``, ints).
    """
    users = [yaml.safe_load(yaml.safe_dump(c)) or {} for c in user_configs]  # as from a file
    config = _load("default.yaml")
    for user in users:
        update_config(config, user)  # Snakemake's merge of --configfile over configfile:
    plan.replace_sweeps(config, users)
    try:
        validate(config, schema)
    except WorkflowError as err:
        hints = plan.unknown_keys(config, _yaml(SCHEMA))
        return "\n".join([str(err), *hints])
    plan.replace_sweeps(config, users)
    try:
        plan.check_config(config)
    except ValueError as err:
        return str(err)
    return None


# (id, override merged over configs/smoke.yaml, words the error must contain: the key's path in
# jsonschema's notation and the allowed values or limit)
BAD_CONFIGS = [
    ("unknown-top-level-key", {"methods": ["paper"]}, ["'methods' was unexpected"]),
    (
        "unknown-study-key",
        {"dlt": {"n_pointz": 8}},
        [
            "['dlt']",
            "'n_pointz' was unexpected",
            allowed_keys("dlt"),
        ],
    ),
    (
        "unknown-method",
        {"triangulation": {"methods": ["paper", "bogus"]}},
        [
            "['triangulation']['methods'][1]",
            "'bogus' is not one of " + allowed_methods("triangulation"),
        ],
    ),
    (
        "unknown-variant",
        {"eye_in_hand": {"methods": ["paper/printed", "paper/literal"]}},
        [
            "['eye_in_hand']['methods'][1]",
            "'paper/literal' is not one of " + allowed_methods("eye_in_hand"),
        ],
    ),
    (
        "method-of-another-study",
        {"locate": {"methods": ["midpoint"]}},
        ["['locate']['methods'][0]", "'midpoint' is not one of " + allowed_methods("locate")],
    ),
    (
        "unknown-handeye-method",
        {"handeye": {"methods": ["PARK", "park"]}},
        [
            "['handeye']['methods'][1]",
            "'park' is not one of " + allowed_methods("handeye"),
        ],
    ),
    (
        "empty-method-list",
        {"dlt": {"methods": []}},
        ["['dlt']['methods']", "should be non-empty"],
    ),
    (
        "repeated-method",
        {"dlt": {"methods": ["gold", "gold"]}},
        ["['dlt']['methods']", "has non-unique elements"],
    ),
    (
        "unknown-sweep",
        {"dlt": {"sweeps": {"focal_mm": [8.0]}}},
        ["['dlt']['sweeps']", "'focal_mm' was unexpected"],
    ),
    (
        "unknown-headline-sweep",
        {"locate": {"headline": {"sweep": "bogus", "x": 0.5}}},
        [
            "['locate']['headline']['sweep']",
            "'bogus' is not one of",
            "'known_error_mm'",
            "'sigma_px'",
        ],
    ),
    (
        "wrong-type-trials",
        {"dlt": {"trials": "many"}},
        ["['dlt']['trials']", "is not of type 'integer'"],
    ),
    (
        "fractional-chunks",
        {"triangulation": {"chunks": 1.5}},
        ["['triangulation']['chunks']", "is not of type 'integer'"],
    ),
    (
        "wrong-type-sweep",
        {"locate": {"sweeps": {"sigma_px": 0.5}}},
        ["['locate']['sweeps']['sigma_px']", "is not of type 'array'"],
    ),
    (
        "negative-noise",
        {"dlt": {"nominal": {"sigma_px": -0.5}}},
        ["['dlt']['nominal']['sigma_px']", "less than the minimum of 0"],
    ),
    (
        "negative-noise-in-sweep",
        {"triangulation": {"sweeps": {"sigma_px": [0.0, -1.0]}}},
        ["['triangulation']['sweeps']['sigma_px'][1]", "less than the minimum of 0"],
    ),
    (
        "negative-known-error",
        {"locate": {"nominal": {"known_error_mm": -1.0}}},
        ["['locate']['nominal']['known_error_mm']", "less than the minimum of 0"],
    ),
    (
        "five-calibration-points",
        {"dlt": {"sweeps": {"n_points": [5.0, 8.0]}}},
        ["['dlt']['sweeps']['n_points'][0]", "less than the minimum of 6"],
    ),
    (
        "fractional-calibration-points",
        {"dlt": {"sweeps": {"n_points": [8.0, 7.5]}}},
        ["['dlt']['sweeps']['n_points'][1]", "is not of type 'integer'"],
    ),
    (
        "fractional-nominal-calibration-points",
        {"dlt": {"nominal": {"n_points": 7.5}}},
        ["['dlt']['nominal']['n_points']", "is not of type 'integer'"],
    ),
    (
        "fractional-poses",
        {"handeye": {"sweeps": {"n_poses": [3.0, 4.5]}}},
        ["['handeye']['sweeps']['n_poses'][1]", "is not of type 'integer'"],
    ),
    (
        "five-locate-calibration-points",
        {"locate": {"n_cal": 5}},
        ["['locate']['n_cal']", "less than the minimum of 6"],
    ),
    (
        "empty-sweep",
        {"triangulation": {"sweeps": {"distance_mm": []}}},
        ["['triangulation']['sweeps']['distance_mm']", "non-empty"],
    ),
    (
        "zero-trials",
        {"eye_in_hand": {"trials": 0}},
        ["['eye_in_hand']['trials']", "less than the minimum of 1"],
    ),
    (
        "duplicate-sweep-points",
        {"dlt": {"sweeps": {"sigma_px": [0.5, 0.5]}}},
        ["['dlt']['sweeps']['sigma_px']", "non-unique"],
    ),
    (
        "confidence-level-above-one",
        {"bootstrap": {"level": 1.5}},
        ["['bootstrap']['level']", "greater than the maximum of 0.999"],
    ),
    ("negative-seed", {"base_seed": -1}, ["['base_seed']", "less than the minimum of 0"]),
    (
        "infinite-noise",
        {"triangulation": {"nominal": {"sigma_px": float("inf")}}},
        ["['triangulation']['nominal']['sigma_px']", "greater than the maximum of 10"],
    ),
]

# the same, for constraints JSON schema cannot express (eyebench.study.plan.check_config)
MISSING_CHECKS = [
    (
        "nan-in-sweep",
        {"triangulation": {"sweeps": {"sigma_px": [float("nan"), 0.5]}}},
        ["config['triangulation']['sweeps']['sigma_px'][0]", "not finite"],
    ),
    (
        "nan-nominal",
        {"locate": {"nominal": {"sigma_px": float("nan")}}},
        ["config['locate']['nominal']['sigma_px']", "not finite"],
    ),
    (
        "more-chunks-than-trials",
        {"dlt": {"trials": 1, "chunks": 2}},
        ["config['dlt']['chunks']", "config['dlt']['trials']", "between 1 and 1"],
    ),
    (
        "headline-point-not-in-sweep",
        {"dlt": {"headline": {"sweep": "sigma_px", "x": 0.77}}},
        ["config['dlt']['headline']['x']", "0.77", "[0.0, 0.5]"],
    ),
]


ALL_CASES = BAD_CONFIGS + MISSING_CHECKS


def _check_rejected(schema, case) -> None:
    name, override, words = case
    error = workflow_config_error(schema, _load("smoke.yaml"), override)
    assert error is not None, f"{name}: the bad config was accepted"
    missing = [w for w in words if w not in error]
    assert not missing, f"{name}: the message lacks {missing}:\n{error}"


@pytest.mark.parametrize("case", BAD_CONFIGS, ids=[c[0] for c in BAD_CONFIGS])
def test_a_bad_config_fails_naming_the_key(schema, case):
    _check_rejected(schema, case)


@pytest.mark.parametrize("case", MISSING_CHECKS, ids=[c[0] for c in MISSING_CHECKS])
def test_a_bad_config_the_schema_cannot_express(schema, case):
    _check_rejected(schema, case)


@pytest.mark.parametrize("configs", [(), ("smoke.yaml",)], ids=["default", "smoke"])
def test_the_shipped_configs_are_accepted(schema, configs):
    assert workflow_config_error(schema, *(_load(c) for c in configs)) is None


def _case(name: str):
    return next(c for c in ALL_CASES if c[0] == name)


@pytest.mark.pipeline
@pytest.mark.parametrize("name", ["unknown-method", "more-chunks-than-trials"])
def test_the_workflow_refuses_a_bad_config_before_any_job(tmp_path, name):
    """``snakemake -n`` in a copy of the workflow: the same message, no job, nothing written.

    One case of the schema, one of ``plan.check_config``.
    """
    work = copy_workflow(tmp_path)
    _, override, words = _case(name)
    (work / "configs" / "bad.yaml").write_text(yaml.safe_dump(override))
    cmd = [snakemake_executable(), "-n", "--configfile", "configs/smoke.yaml", "configs/bad.yaml"]
    res = subprocess.run(cmd, cwd=work, capture_output=True, text=True, timeout=120)
    out = res.stdout + res.stderr
    assert res.returncode != 0, f"{name}: the bad config was accepted\n{out[-2000:]}"
    assert not (work / "results").exists(), "a job ran"
    assert "Job stats" not in out and "rule " not in out, "a DAG of jobs was built"
    missing = [w for w in words if w not in out]
    assert not missing, f"{name}: the message lacks {missing}:\n{out[-2000:]}"
