from snakemake.utils import min_version

min_version("9.0")


configfile: "configs/default.yaml"


report: "report/workflow.rst"


include: "workflow/rules/common.smk"
include: "workflow/rules/methods.smk"
include: "workflow/rules/aggregate.smk"
include: "workflow/rules/figures.smk"
include: "workflow/rules/report.smk"
include: "workflow/rules/glance.smk"


rule all:
    input:
        all_targets(),


# A local run forks its jobs from one warm process that has imported numpy, SciPy, OpenCV,
# pandas and the studies once (eyebench.jobserver); each job stays one Snakemake job with its
# own files and log. EYEBENCH_JOBSERVER=off runs every job in a process of its own.
onstart:
    from eyebench import jobserver

    jobserver.start(
        enabled=getattr(workflow, "local_exec", False) and workflow.is_main_process
    )


onsuccess:
    from eyebench import jobserver

    jobserver.stop()


onerror:
    from eyebench import jobserver

    jobserver.stop()
