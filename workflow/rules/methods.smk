# The jobs that run experiments: one Monte-Carlo chunk (study, sweep, x, chunk) each, and one
# job per table study of eyebench.study.registry. Every chunk has a checksum file written after
# it; common.smk forces the job of a chunk that fails it.


rule mc_chunk:
    output:
        parquet="results/raw/{study}/{sweep}/{x}/chunk{chunk}.parquet",
        sha256="results/raw/{study}/{sweep}/{x}/chunk{chunk}.parquet.sha256",
    log:
        "logs/raw/{study}/{sweep}/{x}/chunk{chunk}.log",
    params:
        code=chunk_code,
        section=study_section,
        seed=job_seed,
        n_trials=job_n_trials,
    run:
        run_job(input, output, params, wildcards, threads, resources, log, rule)


for table_study in TABLE_STUDIES:

    rule:
        name:
            f"table_{table_study.name}"
        input:
            table_inputs(table_study),
            **table_reads(table_study),
        output:
            **table_outputs(table_study),
        log:
            f"logs/tables/{table_study.name}.log",
        params:
            code=code_version(table_study.code),
            study=table_study.name,
            section=config.get(table_study.name, {}),
        run:
            run_job(input, output, params, wildcards, threads, resources, log, rule)
