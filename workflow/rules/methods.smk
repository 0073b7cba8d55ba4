# The Monte-Carlo chunk jobs: one (study, sweep, x, chunk) each. A chunk's checksum file is
# written after it; common.smk deletes a chunk that fails it, so that it is rebuilt.


rule mc_chunk:
    output:
        "results/raw/{study}/{sweep}/{x}/chunk{chunk}.parquet",
        "results/raw/{study}/{sweep}/{x}/chunk{chunk}.parquet.sha256",
    log:
        "logs/raw/{study}/{sweep}/{x}/chunk{chunk}.log",
    resources:
        mem_mb=2000,
        runtime=30,
    params:
        code=chunk_code,
        section=study_section,
        seed=job_seed,
        n_trials=job_n_trials,
    script:
        "../scripts/run_chunk.py"


rule psi_map:
    output:
        parquet="results/tidy/psi_map.parquet",
        sha256="results/tidy/psi_map.parquet.sha256",
        csv="results/tidy/psi_map.csv",
    log:
        "logs/psi_map.log",
    resources:
        mem_mb=2000,
        runtime=30,
    params:
        code=code_version("eyebench.study.psi_map"),
        section=config["psi_map"],
    script:
        "../scripts/psi_map.py"
