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
