# Merge chunk files into tidy tables, then summarise them into the report tables.


# Small jobs (seconds each): with --executor slurm they run on the submitting host.
localrules:
    merge,
    study_table,
    headline,
    zhang,


rule merge:
    input:
        chunk_files,
        chunk_checksums,
    output:
        parquet="results/tidy/{study}.parquet",
        sha256="results/tidy/{study}.parquet.sha256",
        csv="results/tidy/{study}.csv",
        provenance="results/tidy/{study}.provenance.json",
    log:
        "logs/merge/{study}.log",
    resources:
        mem_mb=4000,
        runtime=15,
    params:
        code=code_version("eyebench.study.aggregate"),
        study="{study}",
    script:
        "../scripts/merge.py"


rule study_table:
    input:
        "results/tidy/{study}.parquet",
        "results/tidy/{study}.parquet.sha256",
    output:
        csv="results/tables/{study}.csv",
        csv_sha256="results/tables/{study}.csv.sha256",
        parquet="results/tables/{study}.parquet",
        parquet_sha256="results/tables/{study}.parquet.sha256",
        html=report(
            "results/tables/{study}.html",
            caption="../../report/study_table.rst",
            category="4 Tables",
            subcategory="{study}",
            labels={"study": "{study}", "type": "summary table"},
        ),
    log:
        "logs/tables/{study}.log",
    resources:
        mem_mb=2000,
        runtime=15,
    params:
        code=code_version("eyebench.study.aggregate"),
        study="{study}",
    script:
        "../scripts/study_table.py"


rule headline:
    input:
        tables=study_tables(),
        checksums=[f"{path}.sha256" for path in study_tables()],
    output:
        csv="results/tables/headline.csv",
        provenance="results/tables/headline.provenance.json",
        html=report(
            "results/tables/headline.html",
            caption="../../report/headline.rst",
            category="2 Headline",
            labels={"table": "headline"},
        ),
    log:
        "logs/tables/headline.log",
    resources:
        mem_mb=2000,
        runtime=15,
    params:
        code=code_version("eyebench.study.aggregate"),
        headline=headline_conditions(),
    script:
        "../scripts/headline.py"


rule zhang:
    output:
        csv="results/tables/zhang.csv",
        provenance="results/tables/zhang.provenance.json",
        html=report(
            "results/tables/zhang.html",
            caption="../../report/zhang.rst",
            category="4 Tables",
            subcategory="zhang (real data)",
            labels={"study": "zhang", "type": "real-data table"},
        ),
    log:
        "logs/tables/zhang.log",
    resources:
        mem_mb=2000,
        runtime=15,
    params:
        code=code_version("eyebench.study.aggregate"),
        source="eyebench/data/zhang1998",
    script:
        "../scripts/zhang.py"
