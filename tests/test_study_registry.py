"""The study registry: one entry per study, the contract it describes, and the import layers.

Every list of studies (plan, workflow targets, findings, figures, schema) must follow the
registry; the domain packages never import the study layer.
"""

import ast
from pathlib import Path

import pytest
import yaml

from eyebench import _code
from eyebench.study import plan, registry

ROOT = Path(__file__).resolve().parents[1]
SCHEMA = yaml.safe_load((ROOT / "workflow" / "schemas" / "config.schema.yaml").read_text())
DEFAULT = yaml.safe_load((ROOT / "configs" / "default.yaml").read_text())
DOMAIN = ("eyebench.paper", "eyebench.scenes", "eyebench.baselines", "eyebench.bounds",
          "eyebench.handeye", "eyebench.real", "eyebench.variants", "eyebench.zhang")  # fmt: skip


def test_every_study_is_registered_once_in_report_order():
    names = registry.names()
    assert len(set(names)) == len(names)
    assert names == (
        "eye_in_hand",
        "dlt",
        "locate",
        "triangulation",
        "handeye",
        "uncertainty",
        "uncertainty_real",
        "psi_map",
        "zhang",
        "real_eye_in_hand",
        "real_rig",
        "real_stereo",
    )
    assert plan.MC_STUDIES == tuple(s.name for s in registry.monte_carlo_studies())
    with pytest.raises(ValueError, match="expected one of"):
        registry.study("bogus")


@pytest.mark.parametrize("study", registry.monte_carlo_studies(), ids=lambda s: s.name)
def test_a_monte_carlo_study_keeps_its_contract(study):
    module = study._module()
    assert callable(module.run_chunk)
    assert study.method_labels and study.metrics
    # what the config may select is what the study runs
    enum = SCHEMA["properties"][study.name]["properties"]["methods"]["items"]["enum"]
    assert tuple(enum) == study.method_labels
    assert study.name in DEFAULT and set(DEFAULT[study.name]) >= {"trials", "chunks", "sweeps"}
    for ref in (study.summary, study.figures, study.findings):
        assert callable(registry.resolve(ref)), ref
    assert study.code == (study.module, "eyebench.study.runner")


@pytest.mark.parametrize("study", registry.table_studies(), ids=lambda s: s.name)
def test_a_table_study_names_its_outputs(study):
    assert callable(study._module().run_table)
    assert study.outputs and all(p.startswith("results/") for p in study.outputs.values())
    assert set(study.outputs.values()) <= set(plan.final_targets(DEFAULT))


def test_every_findings_table_is_a_target_and_every_study_a_section():
    targets = set(plan.final_targets(DEFAULT))
    for study in registry.STUDIES:
        for name in study.findings_tables:
            assert registry.table_paths()[name] in targets, name
        if study.monte_carlo:
            assert {study.tidy_path, study.table_path, study.figure_dir} <= targets


def test_figures_have_a_style_for_every_method_label():
    from eyebench.study.figures import METHOD_STYLE

    for study in registry.monte_carlo_studies():
        if study.figures == "eyebench.study.uncertainty:figures":
            continue  # styles per estimator and prediction: tests/test_uncertainty_study.py
        for label in study.method_labels:
            assert label in METHOD_STYLE, (study.name, label)


def test_the_registry_imports_nothing_heavy():
    """The workflow reads the registry while Snakemake builds its DAG; chunk jobs import it."""
    tree = ast.parse(Path(registry.__file__).read_text())
    imported = {a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names} | {
        n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)
    }
    assert imported <= {"__future__", "importlib", "collections.abc", "dataclasses", "typing"}


def _import_graph() -> dict[str, set[str]]:
    graph = {}
    for mod in _code.package_modules():
        path = _code.module_file(mod)
        graph[mod] = {m for m in _code._imports(mod, path) if _code.module_file(m) is not None}
    return graph


def test_no_domain_package_imports_the_study_layer():
    offenders = [
        (mod, dep)
        for mod, deps in _import_graph().items()
        if mod.startswith(DOMAIN)
        for dep in deps
        if dep.startswith(("eyebench.study", "eyebench.workflow"))
    ]
    assert not offenders, offenders


def test_the_package_has_no_import_cycle():
    graph = _import_graph()
    state: dict[str, int] = {}

    def visit(mod: str, stack: list[str]) -> None:
        state[mod] = 1
        for dep in sorted(graph.get(mod, ())):
            # a package's __init__ is imported before its modules: not an edge back
            if mod.startswith(dep + "."):
                continue
            if state.get(dep) == 1:
                pytest.fail("import cycle: " + " -> ".join([*stack, mod, dep]))
            if dep not in state:
                visit(dep, [*stack, mod])
        state[mod] = 2

    for mod in sorted(graph):
        if mod not in state:
            visit(mod, [])
