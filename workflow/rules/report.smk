# Findings generated from the tables; the report page itself is snakemake --report.


rule findings:
    input:
        tables=study_tables(),
        headline="results/tables/headline.csv",
        psi_map="results/tidy/psi_map.parquet",
        handeye="results/handeye_findings.rst",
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
        headline=headline_conditions(),
    script:
        "../scripts/findings.py"
