# Hand-eye study (eye-in-hand end to end): its chunks, tidy table and summary table come from
# the generic rules (handeye is one of eyebench.study.plan.MC_STUDIES); these rules add the
# error budget, the hand-eye error and failure-rate figures, and the study's findings.


rule handeye_budget:
    input:
        "results/tidy/handeye.parquet",
    output:
        csv="results/tables/handeye_budget.csv",
        html=report(
            "results/tables/handeye_budget.html",
            caption="../../report/handeye_budget_table.rst",
            category="Tables",
            subcategory="handeye",
            labels={"study": "handeye", "type": "error budget"},
        ),
        png=report(
            "results/figures/handeye_budget.png",
            caption="../../report/handeye_budget.rst",
            category="Figures",
            subcategory="handeye",
            labels={"study": "handeye", "sweep": "error budget"},
        ),
    log:
        "logs/handeye/budget.log",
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
            category="Figures",
            subcategory="handeye",
            labels={"study": "handeye", "sweep": "{sweep} (hand-eye methods)"},
        ),
    log:
        "logs/handeye/method_figures.log",
    script:
        "../scripts/handeye_method_figures.py"


rule handeye_findings:
    input:
        "results/tidy/handeye.parquet",
    output:
        "results/handeye_findings.rst",
    log:
        "logs/handeye/findings.log",
    params:
        nominal=config["handeye"]["nominal"],
    script:
        "../scripts/handeye_findings.py"
