# Figures, drawn from the summary and study tables.


# Small jobs (seconds each): with --executor slurm they run on the submitting host, not as Slurm
# jobs, which saves each a place in the queue and a Snakemake start-up on a node.
localrules:
    sweep_figures,
    printed_vs_corrected,
    psi_map_figure,
    scene_figure,


rule sweep_figures:
    input:
        table="results/tables/{study}.csv",
        sha256="results/tables/{study}.csv.sha256",
    output:
        report(
            directory("results/figures/{study}"),
            patterns=["{sweep}.png"],
            caption="../../report/sweep_figure.rst",
            category="3 Figures",
            subcategory="{study}",
            labels=sweep_figure_labels,
        ),
    log:
        "logs/figures/{study}.log",
    params:
        code=code_version("eyebench.study.figures"),
        sweeps=study_sweeps,
    run:
        run_job(input, output, params, wildcards, threads, resources, log, rule)


rule printed_vs_corrected:
    input:
        table="results/tables/eye_in_hand.csv",
        sha256="results/tables/eye_in_hand.csv.sha256",
    output:
        report(
            "results/figures/printed_vs_corrected.png",
            caption="../../report/printed_vs_corrected.rst",
            category="3 Figures",
            subcategory="eye_in_hand",
            labels=fixed_figure_labels("printed_vs_corrected"),
        ),
    log:
        "logs/figures/printed_vs_corrected.log",
    params:
        code=code_version("eyebench.study.figures"),
    run:
        run_job(input, output, params, wildcards, threads, resources, log, rule)


rule psi_map_figure:
    input:
        map="results/tidy/psi_map.parquet",
        sha256="results/tidy/psi_map.parquet.sha256",
    output:
        report(
            "results/figures/psi_map.png",
            caption="../../report/psi_map.rst",
            category="3 Figures",
            subcategory="eye_in_hand",
            labels=fixed_figure_labels("psi_map"),
        ),
    log:
        "logs/figures/psi_map.log",
    params:
        code=code_version("eyebench.study.figures"),
    run:
        run_job(input, output, params, wildcards, threads, resources, log, rule)


rule scene_figure:
    output:
        report(
            "results/figures/scene3d.png",
            caption="../../report/scene3d.rst",
            category="5 Scenes",
            labels=fixed_figure_labels("scene3d"),
        ),
    log:
        "logs/figures/scene3d.log",
    params:
        code=code_version("eyebench.study.figures"),
        seed=config["base_seed"],
    run:
        run_job(input, output, params, wildcards, threads, resources, log, rule)
