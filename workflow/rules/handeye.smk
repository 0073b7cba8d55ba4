# Hand-eye study (eye-in-hand end to end): its chunks, tidy table and summary table come from
# the generic rules (handeye is one of eyebench.study.plan.MC_STUDIES); these rules add the
# error budget, the hand-eye error and failure-rate figures, and the study's findings.


# Small jobs on the tidy table: with --executor slurm they run on the submitting host, not as
# Slurm jobs.
localrules:
    handeye_budget,
    handeye_method_figures,
    handeye_findings,


rule handeye_budget:
    input:
        "results/tidy/handeye.parquet",
    output:
        csv="results/tables/handeye_budget.csv",
        provenance="results/tables/handeye_budget.provenance.json",
        html=report(
            "results/tables/handeye_budget.html",
            caption="../../report/handeye_budget_table.rst",
            category="4 Tables",
            subcategory="handeye",
            labels={"study": "handeye", "type": "error budget"},
        ),
        png=report(
            "results/figures/handeye_budget.png",
            caption="../../report/handeye_budget.rst",
            category="3 Figures",
            subcategory="handeye",
            labels={"study": "handeye", "sweep": "error budget"},
        ),
    log:
        "logs/handeye/budget.log",
    resources:
        mem_mb=2000,
        runtime=15,
    params:
        code=code_version("eyebench.handeye.report"),
    script:
        "../scripts/handeye_budget.py"


rule handeye_method_figures:
    input:
        "results/tidy/handeye.parquet",
    output:
        report(
            directory("results/figures/handeye_methods"),
            patterns=["{sweep}.png"],
            caption="../../report/handeye_methods.rst",
            category="3 Figures",
            subcategory="handeye",
            labels={"study": "handeye", "sweep": "{sweep} (hand-eye methods)"},
        ),
    log:
        "logs/handeye/method_figures.log",
    resources:
        mem_mb=2000,
        runtime=10,
    params:
        code=code_version("eyebench.handeye.report"),
    script:
        "../scripts/handeye_method_figures.py"


rule handeye_findings:
    input:
        "results/tidy/handeye.parquet",
    output:
        "results/handeye_findings.rst",
    log:
        "logs/handeye/findings.log",
    resources:
        mem_mb=2000,
        runtime=15,
    params:
        code=code_version("eyebench.handeye.report"),
        nominal=config["handeye"]["nominal"],
    script:
        "../scripts/handeye_findings.py"
