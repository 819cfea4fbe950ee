# handcad — run `make help` for the targets.
SHELL := bash
.SHELLFLAGS := -eu -o pipefail -c
.DEFAULT_GOAL := help
MAKEFLAGS += --no-builtin-rules

VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed

# USER is also the login name in every shell: only a value given on the
# command line (make parts USER=child) selects a profile.
ifeq ($(origin USER),command line)
PROFILE := $(USER)
else
PROFILE := adult
endif
SEED ?= 0
SIDE ?=
REDO ?= 0
SLICE ?= 0

.PHONY: help parts test bench sweep clean venv

help: ## list the targets
	@grep -E '^[a-z]+:.*## ' $(MAKEFILE_LIST) | sed -E 's/:.*## /\t/' | expand -t 10

$(STAMP): pyproject.toml constraints.txt
	@if command -v uv >/dev/null 2>&1 || python3 -m pip install -q uv >/dev/null 2>&1; then \
	  UV="$$(command -v uv || echo python3 -m uv)"; \
	  $$UV venv -q --allow-existing $(VENV) && $$UV pip install -q --compile-bytecode --python $(PY) -c constraints.txt -e '.[test]'; \
	else \
	  python3 -m venv $(VENV) && $(PY) -m pip install -q -c constraints.txt -e '.[test]'; \
	fi
	@touch $@

venv: $(STAMP) ## create .venv and install handcad with its test tools

# a left hand goes into its own folder beside the right one: out/child_left
OUTDIR := out/$(PROFILE)$(if $(filter left,$(SIDE)),_left,)

parts: $(STAMP) ## optimize (or reuse) and export the part set: make parts [USER=child] [SIDE=left] [REDO=1] [SLICE=1]
	$(PY) -m handcad parts --user $(PROFILE) --seed $(SEED) $(if $(SIDE),--side $(SIDE),) $(if $(filter 1,$(REDO)),--redo,) $(if $(filter 1,$(SLICE)),--slice,) --out $(OUTDIR)

test: $(STAMP) ## run the test suite on every core (pytest-xdist; about 10 minutes on a 2-core machine, the venv included)
	$(PY) -m pytest -q -n auto --dist worksteal

bench: $(STAMP) ## run the benchmarks and print their figures
	@for b in bench/[!_]*.py; do [ "$$b" = bench/sweep.py ] && continue; echo "== $$b"; $(PY) $$b; done

sweep: $(STAMP) ## handcad batch over the supported range and the profiles at seeds 0-4 (by hand; long)
	$(PY) bench/sweep.py

clean: ## remove generated output and the virtual environment
	rm -rf out $(VENV) .pytest_cache .hypothesis
