# Findings generated from the tables; the report page itself is snakemake --report.


# A small job: with --executor slurm it runs on the submitting host, not as a Slurm job.
localrules:
    findings,


rule findings:
    input:
        tables=study_tables(),
        checksums=[f"{path}.sha256" for path in study_tables()],
        headline="results/tables/headline.csv",
        psi_map="results/tidy/psi_map.parquet",
        psi_map_sha256="results/tidy/psi_map.parquet.sha256",
        handeye="results/handeye_findings.rst",
        zhang="results/tables/zhang.csv",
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
    resources:
        mem_mb=2000,
        runtime=15,
    params:
        code=code_version("eyebench.study.findings"),
        headline=headline_conditions(),
    script:
        "../scripts/findings.py"
