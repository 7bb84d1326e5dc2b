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

.PHONY: setup test test-floor lint imports demo reports reports-check bench-sampling bench-throughput clean

$(VENV)/.installed: pyproject.toml constraints.txt
	$(PYTHON) -m venv $(VENV)
	$(PIP) install --quiet --upgrade pip
	$(PIP) install --quiet -c constraints.txt -e '.[dev]'
	touch $@

setup: $(VENV)/.installed

test: setup
	$(VENV)/bin/ruff check sb3_fer tests benchmarks examples
	$(PY) -m pytest -n $(PYTEST_WORKERS) -q

# The import contract (pyproject.toml's [tool.importlinter]): the library imports nothing of the lab, nor
# the lab's packages; buffers import no algorithm. tests/test_core_install.py checks it at run time.
imports: setup
	$(VENV)/bin/lint-imports

lint: setup
	$(VENV)/bin/ruff check sb3_fer tests benchmarks examples
	$(VENV)/bin/ruff format --check sb3_fer tests benchmarks examples
	$(VENV)/bin/mypy sb3_fer

# The buffer and algorithm tests at the oldest SB3 that pyproject.toml allows (and a gymnasium it
# accepts): an overlay venv holding only those two, in front of .venv's site-packages.
SB3_FLOOR ?= 2.7.0
GYMNASIUM_FLOOR ?= 1.2.3
FLOOR_VENV := .venv-floor
FLOOR_TESTS := tests/test_stock_equality.py tests/test_gather.py tests/test_buffer_contract.py \
	tests/test_sac_fer.py tests/test_prioritized_algorithms.py tests/test_fer_buffer.py \
	tests/test_per_buffer.py tests/test_recency_buffers.py tests/test_focused_window.py tests/test_variants.py \
	tests/test_dqn_n_step.py
$(FLOOR_VENV)/.installed: $(VENV)/.installed Makefile
	rm -rf $(FLOOR_VENV)
	$(PYTHON) -m venv $(FLOOR_VENV)
	$(FLOOR_VENV)/bin/pip install --quiet --no-deps stable-baselines3==$(SB3_FLOOR) gymnasium==$(GYMNASIUM_FLOOR)
	$(FLOOR_VENV)/bin/python -c "import site; print('$(CURDIR)/' + __import__('glob').glob('$(VENV)/lib/python*/site-packages')[0])" \
		> "$$($(FLOOR_VENV)/bin/python -c 'import site; print(site.getsitepackages()[0])')/zz-sb3-fer-venv.pth"
	touch $@

test-floor: $(FLOOR_VENV)/.installed
	$(FLOOR_VENV)/bin/python -c "import stable_baselines3 as s; assert s.__version__ == '$(SB3_FLOOR)', s.__version__"
	$(FLOOR_VENV)/bin/python -m pytest -n $(PYTEST_WORKERS) -q -p no:cacheprovider $(FLOOR_TESTS)

# SAC with uniform replay vs SAC-FER on Pendulum-v1, 2 seeds, 2 processes; table on stdout, PNGs in demo/report.
demo: setup
	$(VENV)/bin/sb3-fer bench --algo sac --env Pendulum-v1 --buffers uniform fer --seeds 2 -n 10000 \
		--eval-freq 1000 --eval-episodes 5 -o demo --jobs 2
	$(VENV)/bin/sb3-fer report demo -o demo/report

# Every committed report folder and figure rebuilt from its results by the command RESULTS.md quotes for it
# (benchmarks/regenerate.yml; about 5 min on 2 cores). reports-check renders into a temp dir instead and
# names each file that differs from the committed one.
reports: setup
	$(PY) benchmarks/regenerate.py

reports-check: setup
	$(PY) benchmarks/regenerate.py --check

bench-sampling: setup
	$(PIP) install --quiet -c constraints.txt -e '.[bench]'
	$(PY) benchmarks/sampling.py

bench-throughput: setup
	$(PY) benchmarks/throughput.py

clean:
	rm -rf $(VENV) $(FLOOR_VENV) demo .pytest_cache
