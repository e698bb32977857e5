# Quick start:  make demo   (set up, run the paper scenario through the ROS 2 graph)
#               make test   (set up, run every test)
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
PACKAGES := src/quad_common src/quad_ros src/quad_sim src/quad_wind src/quad_control src/quad_kernels src/quad_batch src/quad_recording src/quad_analysis src/quad_viz src/quad_bringup
export ROS_AUTOMATIC_DISCOVERY_RANGE := LOCALHOST
DEMO_OUT ?= out/demo
SEED ?= 1

.PHONY: setup demo test test-fast lint bench study pareto clean help

help:
	@echo "make setup   create .venv and install the packages (editable) and dependencies,"
	@echo "             build tf2_msgs (ros2_ws/interfaces) into it"
	@echo "make demo    paper scenario through the multi-process graph: bag, figures, metrics in $(DEMO_OUT)"
	@echo "make test    all tests (unit, closed loop, graph, colcon, hadolint)"
	@echo "make test-fast  tests without ROS graphs and slow ones"
	@echo "make lint    ruff (PEP 8, pyflakes, imports), mypy (mypy.ini), hadolint (Dockerfile)"
	@echo "make bench   speed and memory benchmark against the messaging floor (not a test),"
	@echo "             writes docs/benchmark.{json,md} (BENCH_OLD=DIR: compare with a checkout)"
	@echo "make study   study of 5 controllers under noise and drag (quad-sweep, 2400 runs, resumable):"
	@echo "             results/study.parquet, docs/study.md, docs/figures/study_*.png"
	@echo "make pareto  every law tuned per condition at 16 effort budgets (scripts/pareto.py),"
	@echo "             results/pareto.parquet, docs/pareto.md; adds the tuned laws to the study"

# ros2_ws/interfaces: tf2_msgs built from source (no wheel; docs/tf2_msgs.md), about 15 s
INTERFACES := ros2_ws/interfaces/requirements.txt scripts/build_interfaces.sh \
	$(wildcard ros2_ws/interfaces/*/CMakeLists.txt ros2_ws/interfaces/*/package.xml ros2_ws/interfaces/*/msg/*.msg)

$(VENV)/.installed: requirements.txt $(INTERFACES) $(foreach p,$(PACKAGES),$(p)/setup.py)
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -r requirements.txt
	$(PY) -m pip install --quiet --no-deps $(foreach p,$(PACKAGES),-e $(p))
	scripts/build_interfaces.sh $(VENV)
	touch $@

setup: $(VENV)/.installed

demo: setup
	rm -rf $(DEMO_OUT)
	$(PY) ros2_ws/launch.py --scenario paper --seed $(SEED) --out $(DEMO_OUT)
	$(VENV)/bin/quad-analyze $(DEMO_OUT)/bag --out $(DEMO_OUT)/analysis

# two pytest-xdist workers (conftest.py gives each its own ROS domains): the tests whose
# outcome depends on timing (conftest.TIMING_TESTS) run one at a time on one worker, the
# rest on whichever is free; TEST_WORKERS=1 runs everything one at a time
TEST_WORKERS ?= 2
PYTEST_WORKERS = $(if $(filter 1,$(TEST_WORKERS)),,-n $(TEST_WORKERS) --dist loadgroup)
test: setup
	$(PY) -m pytest -q -rfER $(PYTEST_WORKERS)

test-fast: setup
	$(PY) -m pytest -q -rfER $(PYTEST_WORKERS) -m "not ros and not slow"

lint: setup
	$(VENV)/bin/ruff check .
	$(VENV)/bin/mypy --config-file mypy.ini
	$(VENV)/bin/hadolint docker/Dockerfile

# BENCH_OLD: a checkout to compare with side by side (e.g. a worktree of the pre-restructure
# commit 6ac65ac); BENCH_ARGS: more options (--duration 2 --repeats 1 --warmup 0
# --memory-durations 2,4 --out /tmp/bench for a one-minute smoke run)
BENCH_OLD ?=
BENCH_ARGS ?=
bench: setup
	$(PY) benchmarks/bench.py --out docs $(if $(BENCH_OLD),--old $(BENCH_OLD)) $(BENCH_ARGS)

# The study of issue 15 (docs/study.md): 5 controllers x W20 x sensors x aerodynamics x 20 seeds.
# Unstable or diverged runs are results (--allow-unstable); an interrupted run resumes.
study: setup
	$(VENV)/bin/quad-sweep run --seeds 20 --w20 0,5,10,15 \
		--controllers eso_mpc,pid,mpc_no_eso,se3,indi --sensors none,mocap,vio --aero paper,drag \
		--out results/study.parquet --every 50 --allow-unstable
	$(VENV)/bin/quad-sweep report --table results/study.parquet --out docs

# Every law tuned the same way per condition (scripts/pareto.py: results/pareto.parquet, the
# presets controller_<law>_<condition>.yaml, docs/pareto.md), then the study's conditions with
# the five tuned laws added to results/study.parquet and docs/study.md regenerated
pareto: setup
	$(PY) scripts/pareto.py run --jobs 2
	$(PY) scripts/pareto.py report
	$(VENV)/bin/quad-sweep run --seeds 20 --w20 0,5,10,15 \
		--controllers eso_mpc_tuned,mpc_no_eso_tuned,pid_tuned,se3_tuned,indi_tuned \
		--sensors none,mocap,vio --aero paper,drag --out results/study.parquet --every 50 \
		--allow-unstable
	$(VENV)/bin/quad-sweep report --table results/study.parquet --out docs

clean:
	rm -rf out ros2_ws/build ros2_ws/install ros2_ws/log
