# Two entry points on a fresh machine: `make demo` (main job) and `make test` (test suite).
PY ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: demo test bench verify clean venv

$(STAMP): pyproject.toml
	$(PY) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e '.[test,drivers]'
	touch $(STAMP)

venv: $(STAMP)

demo: $(STAMP)
	$(BIN)/inertest demo

# two phases: everything in parallel, then the wall-clock lab tests alone so that the suite's
# own parallel workers cannot starve the time-scaled simulators they talk to
# one suite at a time per machine (flock, when the machine has it): several checkouts testing
# at once on 2 cores starved each other's time-scaled simulators (load 22, hour-long suites)
LOCK := $(shell command -v flock >/dev/null 2>&1 && echo flock /tmp/inertest-make-test.lock)
test: $(STAMP)
	$(LOCK) sh -c '$(BIN)/python -m pytest -n 2 -m "not wallclock" tests && \
	  $(BIN)/python -m pytest -p no:xdist -m wallclock tests'

bench: $(STAMP)
	$(BIN)/python bench/check_speed.py
	$(BIN)/python bench/dry_run.py
	$(BIN)/python bench/driver_overhead.py
	$(BIN)/python bench/long_record.py $(LONG_RECORD_ARGS)

# longer checks than the suite: one command per line (others add theirs)
verify: $(STAMP)
	INERTEST_CRASH_KILLS=60 $(BIN)/python -m pytest -q -p no:xdist tests/integration/test_crash_resume.py
	INERTEST_CRASH_KILLS=20 INERTEST_CRASH_METHOD=examples/methods/imu_gyro_rates.itm $(BIN)/python -m pytest -q -p no:xdist tests/integration/test_crash_resume.py -k random
	INERTEST_OPTICAL_MC=200 $(BIN)/python -m pytest -q -p no:xdist tests/verification/test_dry_run_optical.py -k monte_carlo -s

clean:
	rm -rf $(VENV) build *.egg-info
