# Findings generated from the tables; the report page itself is snakemake --report.


# A small job: with --executor slurm it runs on the submitting host, not as a Slurm job.
localrules:
    findings,


rule findings:
    input:
        tables=study_tables(),
        checksums=[f"{path}.sha256" for path in study_tables()],
        study_tables=findings_table_paths(),
        verdicts="results/tables/verdicts.csv",
        ranking="results/tables/ranking.csv",
    output:
        rst="results/findings.rst",
        html=report(
            "results/findings.html",
            caption="../../report/findings.rst",
            category="1 Findings",
            labels={"section": "findings"},
        ),
    log:
        "logs/findings.log",
    params:
        code=code_version("eyebench.study.findings"),
        studies=list(MC_STUDIES),
        table_names=findings_table_names(),
        headline=headline_conditions(),
    run:
        run_job(input, output, params, wildcards, threads, resources, log, rule)
