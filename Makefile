# Two entry points on a fresh machine: `make demo` (main job) and `make test` (test suite).
PY ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: demo test bench verify fuzz clean venv

# Python may write its bytecode caches: with PYTHONDONTWRITEBYTECODE set (some CI shells set it)
# every test process recompiled the project and its test modules, 13.3 s of CPU per collection
# of the suite instead of 6.6 s
unexport PYTHONDONTWRITEBYTECODE

# pip's and setuptools' chatter goes to $(VENV)/setup.log (shown only when something fails)
$(STAMP): pyproject.toml
	@$(PY) -m venv $(VENV)
	@echo "set-up: virtual environment $(VENV) ($$($(BIN)/python -V))"
	@$(BIN)/pip install --quiet --upgrade pip > $(VENV)/setup.log 2>&1 || { cat $(VENV)/setup.log; exit 1; }
	@$(BIN)/pip install --quiet -e '.[test,drivers,scale]' >> $(VENV)/setup.log 2>&1 || { cat $(VENV)/setup.log; exit 1; }
	@echo "set-up: installed $$($(BIN)/inertest --version) with the test, driver and scale extras (log: $(VENV)/setup.log)"
	@touch $(STAMP)

venv: $(STAMP)

demo: $(STAMP)
	@$(BIN)/inertest fmu build --summary
	@$(BIN)/inertest demo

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
	$(BIN)/python bench/cold_start.py --empty-cache
	$(BIN)/python bench/dry_run.py
	$(BIN)/python bench/driver_overhead.py
	$(BIN)/python bench/noise.py
	$(BIN)/python bench/predict.py
	$(BIN)/python bench/long_record.py $(LONG_RECORD_ARGS)
	@$(BIN)/python -c 'import imucal' 2>/dev/null || $(BIN)/pip install --quiet -e '.[bench]' >> $(VENV)/setup.log 2>&1
	$(BIN)/python bench/estimators.py

# longer checks than the suite: one command per line (others add theirs)
verify: $(STAMP)
	INERTEST_CRASH_KILLS=60 $(BIN)/python -m pytest -q -p no:xdist tests/integration/test_crash_resume.py
	INERTEST_DRYRUN_MC=200 $(BIN)/python -m pytest -q -s -p no:xdist tests/verification/test_dry_run_accel.py tests/verification/test_dry_run_imu.py tests/verification/test_dry_run_thermal.py -k monte_carlo
	INERTEST_SYNTH_MC=200 $(BIN)/python -m pytest -q -p no:xdist tests/verification/test_estimators_synthetic.py -k monte_carlo
	INERTEST_PREDICT_TRIALS=400 $(BIN)/python -m pytest -q -s -p no:xdist tests/verification/test_predict_coverage.py
	INERTEST_CRASH_KILLS=20 INERTEST_CRASH_METHOD=examples/methods/imu_gyro_rates.itm $(BIN)/python -m pytest -q -p no:xdist tests/integration/test_crash_resume.py -k random
	INERTEST_NOISE_LONG=1 $(BIN)/python -m pytest -q -s -p no:xdist tests/verification/test_dry_run_noise.py tests/verification/test_dry_run_gyro_noise.py tests/verification/test_noise_coverage.py
	INERTEST_RATEGYRO_MC=200 $(BIN)/python -m pytest -q -s -p no:xdist tests/verification/test_dry_run_rate_gyro.py tests/verification/test_dry_run_rate_gyro_scan.py tests/verification/test_dry_run_rate_gyro_runs.py -k "monte_carlo_coverage or (chi_square and not small)"
	FLOATED_MC_TRIALS=200 $(BIN)/python -m pytest -q -s -p no:xdist tests/verification/test_mc_floated.py -k verify
	INERTEST_CENTRIFUGE_MC=200 $(BIN)/python -m pytest -q -s -p no:xdist tests/verification/test_dry_run_centrifuge.py -k monte_carlo
	INERTEST_EMC_MC=200 $(BIN)/python -m pytest -q -s -p no:xdist tests/verification/test_dry_run_emc.py -k monte_carlo
	INERTEST_OPTICAL_MC=200 $(BIN)/python -m pytest -q -p no:xdist tests/verification/test_dry_run_optical.py -k monte_carlo -s
	INERTEST_DTGIMU_MC=200 $(BIN)/python -m pytest -q -s -p no:xdist tests/verification/test_dry_run_imu_gdrift.py tests/verification/test_dry_run_imu_scalar.py tests/verification/test_dry_run_dtg.py -k monte_carlo
	INERTEST_GYROBLOCK_MC=200 $(BIN)/python -m pytest -q -s -p no:xdist tests/verification/test_dry_run_gyro_block.py -k monte_carlo
	INERTEST_VIB_MC=200 $(BIN)/python -m pytest -q -s -p no:xdist tests/verification/test_dry_run_vibration.py -k coverage
	INERTEST_VIB_MC=200 nice -n 19 $(BIN)/python -m pytest -q -s -p no:xdist tests/verification/test_vibration_coverage.py
	INERTEST_VIB_MC=200 nice -n 19 $(BIN)/python -m pytest -q -s -p no:xdist tests/verification/test_acoustic_band_spectrum.py -k coverage
	INERTEST_GYROENV_MC=200 $(BIN)/python -m pytest -q -s -p no:xdist tests/verification/test_dry_run_gyro_centrifuge.py tests/verification/test_dry_run_gyro_magnetic.py tests/verification/test_dry_run_gyro_vibration.py tests/verification/test_dry_run_gyro_resonance.py tests/verification/test_dry_run_gyro_aniso_checks.py tests/verification/test_dry_run_gyro_random_life.py -k coverage_200
	$(MAKE) --no-print-directory fuzz FUZZ_EXAMPLES=2000

# the hypothesis fuzz tests randomised (CI runs them derandomized: tests/fuzz_profiles.py);
# failures are kept in .hypothesis/ and replayed first next time. FUZZ_EXAMPLES per test;
# address space capped (FUZZ_MEM_KB) so that an input that makes the checker allocate without
# bound fails as a MemoryError instead of starting the machine's OOM killer
FUZZ_EXAMPLES ?= 3000
FUZZ_MEM_KB ?= 4000000
FUZZ_TESTS := tests/unit/test_mutations.py tests/unit/test_fuzz_inputs.py tests/integration/test_estimate_fuzz.py
fuzz: $(STAMP)
	ulimit -v $(FUZZ_MEM_KB) && INERTEST_FUZZ=explore INERTEST_FUZZ_EXAMPLES=$(FUZZ_EXAMPLES) \
	  nice -n 19 $(BIN)/python -m pytest -v -p no:xdist $(FUZZ_TESTS)

clean:
	rm -rf $(VENV) build *.egg-info
