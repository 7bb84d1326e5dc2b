# sb3-fer developer commands. Everything runs from a virtual environment in .venv that `make setup`
# creates; constraints.txt keeps torch on the CPU build instead of a multi-GB CUDA download.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
PIP := $(VENV)/bin/pip
export OMP_NUM_THREADS ?= 1
export MPLBACKEND ?= Agg
export SDL_VIDEODRIVER ?= dummy
PYTEST_WORKERS ?= 2

.PHONY: setup test lint demo bench-sampling bench-throughput clean

$(VENV)/.installed: pyproject.toml constraints.txt
	$(PYTHON) -m venv $(VENV)
	$(PIP) install --quiet --upgrade pip
	$(PIP) install --quiet -c constraints.txt -e '.[dev]'
	touch $@

setup: $(VENV)/.installed

test: setup
	$(VENV)/bin/ruff check sb3_fer tests benchmarks examples
	$(PY) -m pytest -n $(PYTEST_WORKERS) -q

lint: setup
	$(VENV)/bin/ruff check sb3_fer tests benchmarks examples
	$(VENV)/bin/ruff format --check sb3_fer tests benchmarks examples

# SAC with uniform replay vs SAC-FER on Pendulum-v1, 2 seeds, 2 processes; table on stdout, PNGs in demo/report.
demo: setup
	$(VENV)/bin/sb3-fer bench --algo sac --env Pendulum-v1 --buffers uniform fer --seeds 2 -n 10000 \
		--eval-freq 1000 --eval-episodes 5 -o demo --jobs 2
	$(VENV)/bin/sb3-fer report demo -o demo/report

bench-sampling: setup
	$(PIP) install --quiet -c constraints.txt -e '.[bench]'
	$(PY) benchmarks/sampling.py

bench-throughput: setup
	$(PY) benchmarks/throughput.py

clean:
	rm -rf $(VENV) demo .pytest_cache
