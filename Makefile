# Entry points for a fresh Debian 12 machine: `make demo` and `make test`
# install what is missing (scripts/install-deps.sh), build, and run.
# CI=true (set by .ci/run) turns compiler warnings into errors.

BUILD_DIR ?= build
BUILD_TYPE ?= Release
JOBS ?= $(shell nproc 2>/dev/null || echo 2)

ifeq ($(CI),true)
  WERROR := ON
else
  WERROR := OFF
endif

SOURCES = $(shell find . \( -path './build*' -o -path './.git' \) -prune -o \
            \( -name '*.h' -o -name '*.cc' \) -type f -print)

FUZZ_SECONDS ?= 60

.PHONY: all deps build test demo bench bench-segment-cv sim-bench sim-arm-bench fuzz format format-check clean

all: build

# The check is local and fast; apt-get runs only when a package is missing.
deps:
	@bash scripts/install-deps.sh --check 2>/dev/null || bash scripts/install-deps.sh

build: deps
	cmake -S . -B $(BUILD_DIR) -DCMAKE_BUILD_TYPE=$(BUILD_TYPE) -DSQGRASP_WERROR=$(WERROR)
	cmake --build $(BUILD_DIR) -j$(JOBS)

# The test suite, then a short bounded fuzzing run of the file readers
# (FUZZ_SECONDS in all, default 60, split evenly between the cloud reader,
# reachability map and robot description fuzzers; FUZZ_SECONDS=0 skips it).
test: build
	ctest --test-dir $(BUILD_DIR) --output-on-failure
	@if [ "$(FUZZ_SECONDS)" != "0" ]; then bash scripts/fuzz.sh $(FUZZ_SECONDS); fi

# The result goes into the build directory, so the work tree stays clean.
demo: build
	$(BUILD_DIR)/bin/sqgrasp demo -o $(BUILD_DIR)/demo.json --html $(BUILD_DIR)/demo.html

# The clutter-removal benchmark (issue 6, docs/sim.md): 100 rounds per
# scenario on ../shared/data/ycb, sqgrasp and the baseline side by side.
sim-bench: build
	@mkdir -p $(BUILD_DIR)/sim
	for scenario in packed pile; do for planner in sqgrasp baseline; do \
	  $(BUILD_DIR)/bin/sqgrasp-sim --scenario $$scenario --rounds 100 --seed 1 \
	    --planner $$planner -o $(BUILD_DIR)/sim/$$scenario-$$planner.json \
	    --plot $(BUILD_DIR)/sim/$$scenario-$$planner.png || exit 1; \
	  $(BUILD_DIR)/bin/sqgrasp-sim --scenario $$scenario --rounds 100 --seed 1 \
	    --planner $$planner --max-object-width 0.08 \
	    -o $(BUILD_DIR)/sim/$$scenario-$$planner-fit.json \
	    --plot $(BUILD_DIR)/sim/$$scenario-$$planner-fit.png || exit 1; \
	done; done

# The arm in the loop (issue 17, docs/sim.md "An arm in the loop"): per
# scenario the free hand, a UR5 with the IK-and-motion filter, the UR5 with
# the robot-agnostic ranking, the UR5 with a reachability map's index in the
# score, a Panda, and the baseline with the free hand and the UR5; 100
# rounds each, seed 1, all 20 YCB objects.
sim-arm-bench: build
	@mkdir -p $(BUILD_DIR)/sim-arm
	$(BUILD_DIR)/bin/sqgrasp reach build --robot ur5 -o $(BUILD_DIR)/sim-arm/ur5.reach
	for scenario in packed pile; do \
	  run() { name=$$1; shift; $(BUILD_DIR)/bin/sqgrasp-sim --scenario $$scenario --rounds 100 \
	    --seed 1 "$$@" -o $(BUILD_DIR)/sim-arm/$$scenario-$$name.json || exit 1; }; \
	  run free; \
	  run ur5 --robot ur5; \
	  run ur5-nofilter --robot ur5 --no-robot-filter; \
	  run ur5-reach --robot ur5 --reach $(BUILD_DIR)/sim-arm/ur5.reach; \
	  run panda --robot panda; \
	  run baseline --planner baseline; \
	  run ur5-baseline --robot ur5 --planner baseline; \
	done

bench: build
	@mkdir -p $(BUILD_DIR)/bench
	$(BUILD_DIR)/bin/sqgrasp-bench-segment --fit -o $(BUILD_DIR)/bench/segment.json
	$(BUILD_DIR)/bin/sqgrasp-bench-plan --benchmark_out=$(BUILD_DIR)/bench/plan.json \
	  --benchmark_out_format=json
	$(BUILD_DIR)/bin/sqgrasp-bench-robot --benchmark_out=$(BUILD_DIR)/bench/robot.json \
	  --benchmark_out_format=json
	$(BUILD_DIR)/bin/sqgrasp-bench-fit -o $(BUILD_DIR)/bench/fit.json

# Cross-validation of the segmentation's parameters on the mOSD learn scenes:
# the ablation, leave-one-category-out and sensitivity tables of
# docs/perception.md (about 15 minutes on 2 cores).
bench-segment-cv: build
	@mkdir -p $(BUILD_DIR)/bench
	$(BUILD_DIR)/bin/sqgrasp-bench-segment --cv 5 -o $(BUILD_DIR)/bench/segment_cv.json

# Fuzzes the PCD/PLY readers, the reachability map file and robot descriptions
# in build-fuzz/ (clang-14, ASan + UBSan; scripts/fuzz.sh).
fuzz: deps
	bash scripts/fuzz.sh $(FUZZ_SECONDS)

format:
	clang-format -i $(SOURCES)

format-check:
	clang-format --dry-run --Werror $(SOURCES)

clean:
	rm -rf $(BUILD_DIR)
