# The two commands a fresh clone needs: `make report` and `make test`.
# Both create .venv with the pinned dependencies (constraints.txt) when it is missing.
PYTHON ?= python3.11
VENV   := .venv
BIN    := $(VENV)/bin
CONFIG ?= configs/default.yaml
CORES  ?= 2
STAMP  := $(VENV)/.eyebench-installed
# One BLAS thread per process: Snakemake and pytest-xdist already run one process per core,
# and threaded BLAS on small matrices only adds contention (and run-to-run jitter).
export OPENBLAS_NUM_THREADS ?= 1
export OMP_NUM_THREADS ?= 1
export MKL_NUM_THREADS ?= 1

.PHONY: report test lint bench clean venv

venv: $(STAMP)

$(STAMP): pyproject.toml constraints.txt
	@test -x $(BIN)/python || $(PYTHON) -m venv $(VENV) || python3 -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --disable-pip-version-check "pip==$$(sed -n 's/^pip==//p' constraints.txt)"
	$(BIN)/python -m pip install --quiet --disable-pip-version-check -c constraints.txt -e '.[test]'
	@touch $(STAMP)

report: $(STAMP)
	$(BIN)/snakemake --configfile $(CONFIG) --cores $(CORES) --printshellcmds
	$(BIN)/snakemake --configfile $(CONFIG) --cores 1 --report results/report.html
	@echo "report: results/report.html"

test: $(STAMP)
	$(BIN)/python -m pytest -n 2 --dist loadgroup

lint: $(STAMP)
	$(BIN)/ruff check src tests workflow
	$(BIN)/snakefmt --check Snakefile workflow/rules

# kernel benchmarks (results/benchmarks/kernels.csv, kernels_throughput.png) and the cold study
# timed with 1 and 2 cores (results/benchmarks/study.csv); docs/performance.md
bench: $(STAMP)
	$(BIN)/python -m eyebench.bench

clean:
	rm -rf results .snakemake
