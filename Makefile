# The two commands a fresh clone needs: `make report` and `make test`.
# Both create .venv with the pinned dependencies (constraints.txt) when it is missing.
# Python 3.12 (mrcal ships wheels for 3.12 and 3.13 only). A pyenv shim that does not serve 3.12
# is skipped; set PYTHON=/path/to/python3.12 to choose one.
PYTHON ?= $(firstword $(foreach p,python3.12 $(wildcard $(HOME)/.pyenv/versions/3.12*/bin/python3.12) /usr/bin/python3.12 /usr/local/bin/python3.12,$(shell $(p) -c 'import sys; assert sys.version_info[:2] == (3, 12); print("$(p)")' 2>/dev/null)))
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

.PHONY: report report-zip test lint bench clean venv

venv: $(STAMP)

$(STAMP): pyproject.toml constraints.txt setup.py src/eyebench/paper/_small.c
	@if [ -x $(BIN)/python ] && ! $(BIN)/python -c 'import sys; assert sys.version_info[:2] == (3, 12)' 2>/dev/null; then \
	  echo "$(VENV) is not a Python 3.12 venv (eyebench moved to 3.12 for mrcal): recreating it"; rm -rf $(VENV); fi
	@if [ ! -x $(BIN)/python ]; then \
	  if [ -z "$(PYTHON)" ]; then echo "eyebench needs Python 3.12 (mrcal has wheels for 3.12/3.13 only): none found on PATH or under ~/.pyenv; install it or run make PYTHON=/path/to/python3.12"; exit 1; fi; \
	  $(PYTHON) -m venv $(VENV); fi
	$(BIN)/python -m pip install --quiet --disable-pip-version-check "pip==$$(sed -n 's/^pip==//p' constraints.txt)"
	$(BIN)/python -m pip install --quiet --disable-pip-version-check -c constraints.txt -e '.[test]'
	@# mrcal without its GUI dependency pyfltk; its other dependencies come with the extras above
	$(BIN)/python -m pip install --quiet --disable-pip-version-check --no-deps -c constraints.txt mrcal
	@touch $(STAMP)

report: $(STAMP)
	@# delete truncated or corrupt intermediate files (checksum mismatch), so that this run rebuilds them
	$(BIN)/python -m eyebench.workflow repair results
	$(BIN)/snakemake --configfile $(CONFIG) --cores $(CORES) --printshellcmds
	$(BIN)/snakemake --configfile $(CONFIG) --cores 1 --report results/report.html
	@echo "report: results/report.html"

# the same report as a zip of a small site (one page per item, links between items work): the
# better read once there are many figures; unzip it and open report.html inside
report-zip: $(STAMP)
	$(BIN)/snakemake --configfile $(CONFIG) --cores $(CORES) --printshellcmds
	$(BIN)/snakemake --configfile $(CONFIG) --cores 1 --report results/report.zip
	@echo "report: results/report.zip (unzip it, then open report.html inside)"

test: $(STAMP)
	$(BIN)/python -m pytest -n 2 --dist loadgroup

lint: $(STAMP)
	$(BIN)/ruff check src tests workflow
	$(BIN)/snakefmt --check Snakefile workflow/rules

# kernel benchmarks (results/benchmarks/kernels.csv, kernels_throughput.png) and the cold study
# timed with 1 and 2 cores, and with 2 cores without the job server (results/benchmarks/study.csv);
# docs/performance.md
bench: $(STAMP)
	$(BIN)/python -m eyebench.bench

clean:
	rm -rf results .snakemake
