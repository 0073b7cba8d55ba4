# The report's first page: a verdict for each claim of the paper and the method ranking, from
# the summary tables and the registered tables they read (eyebench.study.glance).


# Small jobs (seconds each): with --executor slurm they run on the submitting host.
localrules:
    verdicts,
    ranking,


rule verdicts:
    input:
        tables=study_tables(),
        checksums=[f"{path}.sha256" for path in study_tables()],
        others=glance_table_paths(),
        errata=errata_doc(),
    output:
        csv="results/tables/verdicts.csv",
        provenance="results/tables/verdicts.provenance.json",
        html=report(
            "results/tables/verdicts.html",
            caption="../../report/verdicts.rst",
            category="0 At a glance",
            labels={"page": "1 verdicts: a verdict for each claim of the paper"},
        ),
    log:
        "logs/tables/verdicts.log",
    params:
        code=code_version("eyebench.study.glance"),
        headline=headline_conditions(),
        table_names=glance_table_names(),
        figures=verdict_figures(),
    run:
        run_job(input, output, params, wildcards, threads, resources, log, rule)


rule ranking:
    input:
        tables=study_tables(),
        checksums=[f"{path}.sha256" for path in study_tables()],
        others=glance_table_paths(),
    output:
        csv="results/tables/ranking.csv",
        provenance="results/tables/ranking.provenance.json",
        html=report(
            "results/tables/ranking.html",
            caption="../../report/ranking.rst",
            category="0 At a glance",
            labels={"page": "2 ranking: which method to use"},
        ),
    log:
        "logs/tables/ranking.log",
    params:
        code=code_version("eyebench.study.glance"),
        base_seed=config["base_seed"],
        table_names=glance_table_names(),
    run:
        run_job(input, output, params, wildcards, threads, resources, log, rule)
