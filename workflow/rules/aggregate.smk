# Merge chunk files into tidy tables, then summarise them into the report tables.


# Small jobs (seconds each): with --executor slurm they run on the submitting host.
localrules:
    merge,
    study_table,
    headline,
    handeye_budget,


rule merge:
    input:
        chunks=chunk_files,
        checksums=chunk_checksums,
    output:
        parquet="results/tidy/{study}.parquet",
        sha256="results/tidy/{study}.parquet.sha256",
        csv="results/tidy/{study}.csv",
        provenance="results/tidy/{study}.provenance.json",
    log:
        "logs/merge/{study}.log",
    resources:
        mem_mb=4000,  # every chunk of a study in memory at once
    params:
        code=code_version("eyebench.study.aggregate"),
    run:
        run_job(input, output, params, wildcards, threads, resources, log, rule)


rule study_table:
    input:
        tidy="results/tidy/{study}.parquet",
        sha256="results/tidy/{study}.parquet.sha256",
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
    params:
        code=code_version("eyebench.study.aggregate"),
    run:
        run_job(input, output, params, wildcards, threads, resources, log, rule)


rule headline:
    input:
        tables=headline_tables(),
        checksums=[f"{path}.sha256" for path in headline_tables()],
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
    params:
        code=code_version("eyebench.study.aggregate"),
        headline=headline_conditions(),
    run:
        run_job(input, output, params, wildcards, threads, resources, log, rule)


rule handeye_budget:
    input:
        tidy="results/tidy/handeye.parquet",
        sha256="results/tidy/handeye.parquet.sha256",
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
            labels=fixed_figure_labels("handeye_budget"),
        ),
    log:
        "logs/tables/handeye_budget.log",
    params:
        code=code_version("eyebench.study.budget"),
    run:
        run_job(input, output, params, wildcards, threads, resources, log, rule)
