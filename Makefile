# SPDX-License-Identifier: MIT
# The two commands a new user types: `make run` and `make test`.
BUILD      ?= build
BUILD_SAN  ?= build-san
JOBS       ?= $(shell nproc)
CMAKE_GEN  := $(shell command -v ninja >/dev/null 2>&1 && echo "-G Ninja")
GRANBENCH  := $(BUILD)/app/granbench

.PHONY: all setup configure build build-san run test test-fast test-san test-heavy test-gate test-mpi suite baseline bench bench-experiments bench-front setup-fuzz fuzz format clean

all: build

setup:
	@scripts/setup.sh

$(BUILD)/CMakeCache.txt: | setup
	cmake -S . -B $(BUILD) $(CMAKE_GEN) -DCMAKE_BUILD_TYPE=Release

build: setup $(BUILD)/CMakeCache.txt
	cmake --build $(BUILD) -j $(JOBS)

# The main job: the bundled benchmark suite (the cheap CI variants of every case in cases/), scored.
run: build
	@scripts/run_suite.sh $(GRANBENCH)

# Unit, regression and end-to-end tests in the release build, the unit tests again under ASan + UBSan, then the
# gate: every bundled case's CI variant scored against its targets and the committed baseline.
test: test-fast test-san test-gate

test-fast: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS) -LE 'bench|heavy|mpi'

# The sanitizer build holds the libraries and their unit tests; the command, the report page, compare/ (plain
# arithmetic on vectors, the slowest to build under the sanitizers) and the benchmarks are tested in the release
# build only, so that `make test` stays within 10 minutes on 2 cores.
$(BUILD_SAN)/CMakeCache.txt: | setup
	cmake -S . -B $(BUILD_SAN) $(CMAKE_GEN) -DCMAKE_BUILD_TYPE=Debug -DGB_SANITIZE=ON -DGB_BUILD_APP=OFF \
	  -DGB_BUILD_REPORT=OFF -DGB_BUILD_BENCH=OFF -DGB_BUILD_COMPARE=OFF

build-san: setup $(BUILD_SAN)/CMakeCache.txt
	cmake --build $(BUILD_SAN) -j $(JOBS)

# The four detection tests on whole 1200 x 1200 films take 40 s under the sanitizers; they run in the release
# build, and detect's smaller tests cover the same code under the sanitizers.
SAN_SKIP := ^(DetectImpact\.TheFirstFrameInWhichTheClustersTouch|Detect\.(EveryDiskFoundCentresAndVelocitiesOfAKnownState|NoiseAndUnevenLightDegradeGracefully|TouchingClustersOnTheWorstFilmAndTheirReport))$$
test-san: build-san
	cd $(BUILD_SAN) && ctest --output-on-failure -j $(JOBS) -L unit -E '$(SAN_SKIP)'

# The heavy suites (label heavy: longer kill/resume loops, the malformed corpus in forked children, detection on
# the worst film): minutes, not part of `make test`.
test-heavy: setup
	cmake -S . -B $(BUILD) $(CMAKE_GEN) -DCMAKE_BUILD_TYPE=Release -DGB_HEAVY_TESTS=ON
	cmake --build $(BUILD) -j $(JOBS)
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS) -L heavy

# `mpirun -np 2 granbench suite` against the serial suite (label mpi). Not in make test: installing Debian's
# libopenmpi-dev took 50 s on the 2-core machine (the limit for make test was 20 s), so this target installs it
# (scripts/setup.sh mpi), reconfigures so that CMake finds MPI, and runs the MPI tests.
test-mpi: setup
	@scripts/setup.sh mpi
	cmake -S . -B $(BUILD) $(CMAKE_GEN) -DCMAKE_BUILD_TYPE=Release -DGB_MPI=ON -DGB_MPI_TESTS=ON
	cmake --build $(BUILD) -j $(JOBS) --target granbench mpi_suite_tests
	cd $(BUILD) && ctest --output-on-failure -L mpi

# One thread per case, so that the values are bit-identical to the committed baseline's on any machine.
# --native-only: the LAMMPS cross-checks (against = "lammps") score skipped in the gate and its baseline. Their two
# LAMMPS runs cost ~40 s of CPU (cases/default and jamming_circle's CI variant: 114 s and 334 s of wall time on
# the loaded 2-core machine), more than make test's margin; `make bench` runs them.
GATE_FLAGS := --variant ci --threads 1 --baseline cases/baseline-ci.json --native-only
test-gate: build
	$(GRANBENCH) gate cases $(GATE_FLAGS) --out $(BUILD)/gate --quiet

# Rewrites cases/baseline-ci.json from a fresh gate run (review the diff before committing it).
baseline: build
	$(GRANBENCH) gate cases $(GATE_FLAGS) --update-baseline --out $(BUILD)/gate

# The full benchmark: every case as written (the 5000-disk scenes take minutes each).
suite: build
	$(GRANBENCH) gate cases --variant full --out run/full

# The simulator against LAMMPS side by side (speed: granbench at skin 0.3 and "auto", LAMMPS at skin 0.3 and at 0.1,
# tuned for the approach scene, the same dt; GB_SKIN2 and LMP_SKIN2 choose the second skins; then the cases' LAMMPS
# cross-checks: bench.sh has installed lmp), then the fits and PIV micro-benchmarks (medians of 5), then the
# four experiment benchmarks as written (10 s each with PIV of both films, ensembles of 8) and their group.
bench: build
	@GB_SKIN2=$(or $(GB_SKIN2),auto) LMP_SKIN2=$(or $(LMP_SKIN2),0.1) scripts/bench.sh $(GRANBENCH)
	$(GRANBENCH) suite cases/default cases/jamming_circle --variant ci --threads 1 --out run/bench/lammps-check
	$(BUILD)/fits/bench_fits --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
	$(BUILD)/piv/bench_piv --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
	$(MAKE) bench-experiments

# The four experiments' full runs and their group (Fig. 7's joint gamma): 51 min of CPU, 86 min of wall time on
# the 2 shared cores (docs/compare.md); --set 'run.dt="adaptive"' takes 25 min of CPU with the same joint gamma.
bench-experiments: build
	$(GRANBENCH) suite cases/experiments --variant full --out run/bench/experiments

# The three jamming-front cases as written (2 x 5000 disks at the paper's c/v0 = 6250; all three at once, one
# thread each) and their group (Sigma against v0 t / a): regime I's benchmark (docs/model.md). On this 2-core
# machine, quiet: 29 min 38 s of wall time, 46 core-minutes (the long ellipse alone about 24 of them).
bench-front: build
	$(GRANBENCH) suite cases/jamming_circle cases/jamming_ellipse_short cases/jamming_ellipse_long --variant full --jobs 3 \
	  --out run/bench/front
	$(GRANBENCH) score run/bench/front --group cases/jamming_collapse/group.toml

# libFuzzer (clang, ASan + UBSan) on the case parser with its [[target]] tables, the initial-conditions CSV reader
# and the frame readers (frames.json, image frames), FUZZ_SECONDS each, seeded with the bundled cases and
# fuzz/seeds/. Findings (crash-*, leak-*, timeout-*) land in $(BUILD_FUZZ)/findings/. Not part of `make test`.
BUILD_FUZZ   ?= build-fuzz
FUZZ_SECONDS ?= 60
$(BUILD_FUZZ)/CMakeCache.txt: | setup-fuzz
	CC=clang CXX=clang++ cmake -S . -B $(BUILD_FUZZ) $(CMAKE_GEN) -DCMAKE_BUILD_TYPE=Debug -DGB_FUZZ=ON \
	  -DGB_SANITIZE=ON -DGB_BUILD_APP=OFF -DGB_BUILD_REPORT=OFF -DGB_BUILD_BENCH=OFF -DGB_BUILD_TESTS=OFF

setup-fuzz:
	@scripts/setup.sh fuzz

fuzz: setup-fuzz $(BUILD_FUZZ)/CMakeCache.txt
	cmake --build $(BUILD_FUZZ) -j $(JOBS) --target fuzz_case fuzz_initial_csv fuzz_frames
	@scripts/fuzz.sh $(BUILD_FUZZ) $(FUZZ_SECONDS)

format:
	@git ls-files '*.cpp' '*.hpp' | xargs clang-format -i

clean:
	rm -rf $(BUILD) $(BUILD_SAN)
