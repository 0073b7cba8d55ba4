"""The config checks the JSON schema cannot express, the schema's coverage, damaged-file repair."""

import copy
import math
from pathlib import Path

import pytest
import yaml
from snakemake.utils import update_config, validate

from eyebench.study import plan, registry, tidy
from eyebench.study._common import Rows

ROOT = Path(__file__).resolve().parents[1]
SCHEMA_PATH = ROOT / "workflow" / "schemas" / "config.schema.yaml"
SCHEMA = yaml.safe_load(SCHEMA_PATH.read_text())


def _config(override: dict | None = None) -> dict:
    """configs/default.yaml with ``override`` merged over it, schema defaults set."""
    cfg = yaml.safe_load((ROOT / "configs" / "default.yaml").read_text())
    update_config(cfg, copy.deepcopy(override or {}))
    validate(cfg, str(SCHEMA_PATH))
    return cfg


@pytest.mark.parametrize("name", ["default.yaml", "smoke.yaml"])
def test_the_shipped_configs_pass(name):
    cfg = _config(yaml.safe_load((ROOT / "configs" / name).read_text()))
    assert plan.config_problems(cfg) == []
    plan.check_config(cfg)
    assert plan.unknown_keys(cfg, SCHEMA) == []


@pytest.mark.parametrize(
    ("override", "words"),
    [
        (
            {"triangulation": {"sweeps": {"sigma_px": [0.0, 0.5, math.nan]}}},
            ["config['triangulation']['sweeps']['sigma_px'][2]", "nan is not finite"],
        ),
        (
            {"dlt": {"nominal": {"origin_depth_mm": math.nan}}},
            ["config['dlt']['nominal']['origin_depth_mm']", "not finite"],
        ),
        (
            {"locate": {"trials": 3, "chunks": 4}},
            ["config['locate']['chunks']: 4 chunks for 3 trials", "between 1 and 3"],
        ),
        (
            {"dlt": {"headline": {"sweep": "sigma_px", "x": 0.77}}},
            ["config['dlt']['headline']['x']: 0.77", "'sigma_px'", "[0.0, 0.25, 0.5, 1.0, 2.0]"],
        ),
        (
            {"handeye": {"headline": {"sweep": "budget", "x": 1.0}}},
            ["config['handeye']['headline']['x']: 1.0", "[0.0]"],
        ),
    ],
)
def test_a_problem_names_the_key_and_the_allowed_values(override, words):
    cfg = _config(override)
    problems = plan.config_problems(cfg)
    assert len(problems) == 1, problems
    with pytest.raises(ValueError, match="invalid config") as err:
        plan.check_config(cfg)
    for word in words:
        assert word in str(err.value), str(err.value)


def test_a_headline_sweep_the_study_lacks():
    cfg = _config()
    cfg["handeye"]["sweeps"].pop("calib_sigma_px")
    (problem,) = plan.config_problems(cfg)
    assert problem.startswith("config['handeye']['headline']['sweep']: 'calib_sigma_px'")
    assert str(sorted(cfg["handeye"]["sweeps"])) in problem


def test_every_problem_is_reported_at_once():
    cfg = _config(
        {"dlt": {"trials": 1, "chunks": 2}, "locate": {"nominal": {"sigma_px": math.nan}}}
    )
    assert len(plan.config_problems(cfg)) == 2


def test_a_headline_x_equal_as_a_float_is_accepted():
    """The headline x is compared as a float value (20 and 20.0 are the same sweep point)."""
    cfg = _config({"dlt": {"headline": {"sweep": "n_points", "x": 20}}})
    assert plan.config_problems(cfg) == []


def test_unknown_keys_list_the_allowed_keys():
    cfg = _config()
    cfg["dlt"]["n_pointz"] = 8
    cfg["locate"]["sweeps"]["sigma"] = [0.5]
    cfg["methods"] = ["paper"]
    assert plan.unknown_keys(cfg, SCHEMA) == [
        "config: unknown key 'methods'; allowed keys: " + ", ".join(sorted(SCHEMA["properties"])),
        "config['dlt']: unknown key 'n_pointz'; allowed keys: camera, chunks, cube_mm, depth_mm, "
        "headline, image_fill, methods, n_test, nominal, sweeps, trials, volume",
        "config['locate']['sweeps']: unknown key 'sigma'; allowed keys: known_error_mm, sigma_px",
    ]


def _leaves(node: dict, path: str):
    yield path, node
    if node.get("type") == "object":
        for key, sub in node.get("properties", {}).items():
            yield from _leaves(sub, f"{path}.{key}")
    if node.get("type") == "array":
        yield from _leaves({"description": "item", **node["items"]}, f"{path}[]")


def test_every_schema_key_has_a_type_bounds_and_a_description():
    bad = []
    for path, node in _leaves(SCHEMA, "config"):
        kind = node.get("type")
        if not node.get("description") or kind is None:
            bad.append(f"{path}: type or description")
        elif kind in ("number", "integer") and "const" not in node:
            low = "minimum" in node or "exclusiveMinimum" in node
            high = "maximum" in node or "exclusiveMaximum" in node
            if not (low and high):
                bad.append(f"{path}: bounds")
        elif (
            kind == "string"
            and "enum" not in node
            and not ("pattern" in node and "maxLength" in node)
        ):
            # a free-form string (a path) is bounded by a pattern and a length instead
            bad.append(f"{path}: enum")
        elif kind == "array" and not ("minItems" in node and "maxItems" in node):
            bad.append(f"{path}: item count")
        elif kind == "object" and node.get("additionalProperties", True) is not False:
            bad.append(f"{path}: open object")
    assert not bad, bad


def _chunks(tmp_path: Path, n: int) -> list[Path]:
    paths = []
    for i in range(n):
        rows = Rows("dlt", "sigma_px", 0.5, i, first=3 * i)
        rows.add("paper", "", "err3d_mm", [0.1, 0.2, 0.3])
        path = tmp_path / f"chunk{i}.parquet"
        tidy.write_tidy(rows.frame(), path, sidecar=False)
        paths.append(path)
    return paths


def test_discard_damaged_deletes_only_damaged_files(tmp_path):
    ok, truncated, flipped, unchecked = _chunks(tmp_path, 4)
    truncated.write_bytes(truncated.read_bytes()[:100])
    data = bytearray(flipped.read_bytes())
    data[len(data) // 2] ^= 0x01
    flipped.write_bytes(bytes(data))
    tidy.checksum_path(unchecked).unlink()
    missing = tmp_path / "chunk9.parquet"
    gone = tidy.discard_damaged([ok, truncated, flipped, unchecked, missing])
    assert [Path(p) for p, _ in gone] == [truncated, flipped, unchecked]
    assert "mismatch" in gone[0][1] and "mismatch" in gone[1][1] and "no checksum" in gone[2][1]
    assert ok.exists() and tidy.checksum_problem(ok) is None
    for (_, problem), path in zip(gone, (truncated, flipped, unchecked), strict=True):
        assert not path.exists()
        assert tidy.checksum_path(path).read_text() == f"damaged: {problem}\n"
    assert tidy.discard_damaged([ok, truncated, flipped, unchecked]) == []


def test_repair_deletes_the_damaged_files_of_any_config(tmp_path):
    """``python -m eyebench.workflow repair``: every checksummed file under results/."""
    results = tmp_path / "results"
    chunk = results / "raw" / "dlt" / "sigma_px" / "0.5" / "chunk0.parquet"
    chunk.parent.mkdir(parents=True)
    rows = Rows("dlt", "sigma_px", 0.5, 0, first=0)
    rows.add("paper", "", "err3d_mm", [0.1, 0.2])
    tidy.write_tidy(rows.frame(), chunk, sidecar=False)
    summary = results / "tables" / "dlt.parquet"
    summary.parent.mkdir(parents=True)
    tidy.write_parquet(rows.frame(), summary, None)
    tidy.write_checksum(summary)
    tidy.write_csv(rows.frame(), summary.with_suffix(".csv"))
    tidy.write_checksum(summary.with_suffix(".csv"))
    (results / "tables" / "headline.csv").write_text("not checksummed\n")
    assert plan.checksummed_files(results) == [
        str(chunk),
        str(summary),
        str(summary.with_suffix(".csv")),
    ]
    assert plan.repair(results) == []
    summary.with_suffix(".csv").write_text("truncated")
    (gone,) = plan.repair(results)
    assert gone[0] == str(summary.with_suffix(".csv")) and "mismatch" in gone[1]
    assert chunk.exists() and summary.exists() and not summary.with_suffix(".csv").exists()
    assert (results / "tables" / "headline.csv").exists()


def test_intermediate_files_are_the_chunks_tidy_and_summary_tables_and_the_psi_map():
    cfg = _config(yaml.safe_load((ROOT / "configs" / "smoke.yaml").read_text()))
    files = plan.intermediate_files(cfg)
    # and the checksummed outputs of the table studies (the psi map, the real-data tables)
    table_outputs = [
        p for s in registry.table_studies() for p in s.outputs.values()
        if f"{p}.sha256" in s.outputs.values()
    ]  # fmt: skip
    assert len(files) == len(plan.jobs(cfg)) + 3 * len(plan.MC_STUDIES) + len(table_outputs)
    assert files[0].startswith("results/raw/") and files[-len(table_outputs) :] == table_outputs
    assert "results/tidy/psi_map.parquet" in table_outputs
    assert "results/tidy/real_eye_in_hand.parquet" in table_outputs
    for name in plan.MC_STUDIES:
        for path in (f"tidy/{name}.parquet", f"tables/{name}.csv", f"tables/{name}.parquet"):
            assert f"results/{path}" in files


# ---- the sweeps a user config lists are the sweeps that run --------------------------------------


def test_a_user_config_listing_sweeps_replaces_the_default_sweeps():
    cfg = _config()
    user = {"dlt": {"sweeps": {"sigma_px": [0.0, 0.5]}}, "locate": {"trials": 7}}
    update_config(cfg, copy.deepcopy(user))  # what Snakemake's merge gives: every default sweep
    assert set(cfg["dlt"]["sweeps"]) > {"sigma_px"}
    notes = plan.replace_sweeps(cfg, [user])
    assert cfg["dlt"]["sweeps"] == {"sigma_px": [0.0, 0.5]}
    assert notes == [
        "dlt: the config file lists sweeps ['sigma_px']; not running the default sweeps "
        "['n_points', 'origin_depth_mm', 'unit_scale']"
    ]
    default = _config()
    for name in ("eye_in_hand", "locate", "triangulation", "handeye"):
        assert cfg[name]["sweeps"] == default[name]["sweeps"]  # no sweeps listed: merged
    assert cfg["locate"]["trials"] == 7
    # the schema's defaults would bring the dropped sweeps back; the workflow drops them again
    validate(cfg, str(SCHEMA_PATH))
    assert plan.replace_sweeps(cfg, [user]) == notes
    assert cfg["dlt"]["sweeps"] == {"sigma_px": [0.0, 0.5]}


def test_the_last_config_file_listing_a_study_sweeps_wins():
    cfg = _config()
    first = {"triangulation": {"sweeps": {"sigma_px": [0.5]}}}
    second = {"triangulation": {"sweeps": {"distance_mm": [1000.0]}}}
    third = {"triangulation": {"trials": 5}}
    for c in (first, second, third):
        update_config(cfg, copy.deepcopy(c))
    plan.replace_sweeps(cfg, [first, second, third])
    assert cfg["triangulation"]["sweeps"] == {"distance_mm": [1000.0]}


def test_a_config_that_lists_every_sweep_drops_nothing():
    smoke = yaml.safe_load((ROOT / "configs" / "smoke.yaml").read_text())
    cfg = _config(smoke)
    before = copy.deepcopy(cfg)
    assert plan.replace_sweeps(cfg, [smoke]) == []
    assert cfg == before


def test_damaged_intermediates_lists_without_deleting(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    cfg = _config(yaml.safe_load((ROOT / "configs" / "smoke.yaml").read_text()))
    path = Path(plan.intermediate_files(cfg)[0])
    path.parent.mkdir(parents=True)
    path.write_bytes(b"not a parquet file")
    tidy.write_checksum(path)
    path.write_bytes(b"not a parquet file, changed")
    found = plan.damaged_intermediates(cfg)
    assert [p for p, _ in found] == [str(path)] and "checksum mismatch" in found[0][1]
    assert path.exists() and path.read_bytes() == b"not a parquet file, changed"
