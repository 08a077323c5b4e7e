# The commands a user types. Each first installs missing Debian packages.
#   make run    build the annloc tool (Release) and run `annloc reproduce`: every
#               experiment on the built-in worlds and shipped logs, report in $(OUT)/report
#   make test   build Release and ASan+UBSan, run the whole test suite in both
#   make bench  build Release and run the benchmarks (annloc against libfann and the peers)
#   make install PREFIX=DIR   build Release and `cmake --install` it into DIR
#   make fuzz   build the libFuzzer targets (clang) and run each FUZZ_SECONDS (default 60)
#   make test-tsan  build the threaded code's tests with ThreadSanitizer and run them
# Set ANNLOC_WERROR=ON to turn warnings into errors (CI does).

JOBS ?= $(shell nproc)
OUT ?= out
PREFIX ?= /usr/local
PRESET_PREFIX := $(if $(filter ON 1 true,$(ANNLOC_WERROR)),ci-,)
RELEASE := $(PRESET_PREFIX)release
ASAN := $(PRESET_PREFIX)asan

FUZZ_SECONDS ?= 60
FUZZ_SMOKE_RUNS ?= 6000
# librosbag reopens its plugins at every bag it opens: about 100 inputs a second.
FUZZ_ROSBAG_RUNS ?= 1500
# The tests that run threads (ParallelFor and the thread pool, the
# threaded trainers, the responsible nets, range profiles and ensembles
# trained with 2 threads, the selection grid, its experiment and compare
# with 2 threads), as binary:gtest-filter pairs, run under
# ThreadSanitizer. A filter that matches no test fails the run.
TSAN_TESTS ?= common_test:ParallelFor*:ThreadPool* \
	nn_test:*ThreadsAgree*:*Parallel*:*Thread* \
	learned_test:ResponsibleNetsTest.*:RangeProfileNetsTest.*:BuildingTest.TrainEnsemble* \
	experiments_test:SelectionTest.*:SelectionExperimentTest.*:CompareExperimentTest.QuickRun*

.PHONY: all deps build build-asan build-tool run install test test-release test-asan test-fuzz \
	test-tsan fuzz build-fuzz bench format clean

all: build

deps:
	@bash scripts/install-deps.sh

build: deps
	@cmake --preset $(RELEASE) >/dev/null
	@cmake --build build/release -j $(JOBS)

build-asan: deps
	@cmake --preset $(ASAN) >/dev/null
	@cmake --build build/asan -j $(JOBS)

# Only the tool: the tests and benchmarks are built by `make test` / `make bench`.
build-tool: deps
	@cmake --preset $(RELEASE) >/dev/null
	@cmake --build build/release --target annloc -j $(JOBS)

run: build-tool
	./build/release/apps/annloc reproduce -o $(OUT)
	@echo "report: $(OUT)/report/index.html"

install: build-tool
	cmake --install build/release --prefix $(PREFIX)

test-release: build
	cd build/release && ctest --output-on-failure -j $(JOBS) --timeout 900

test-asan: build-asan
	cd build/asan && ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 \
	  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
	  ctest --output-on-failure -j $(JOBS) --timeout 1800

build-fuzz: deps
	@cmake --preset fuzz >/dev/null
	@cmake --build build/fuzz --target fuzz_all -j $(JOBS)

# Every parser's fuzz target for FUZZ_SECONDS on its corpus and dictionary.
fuzz: build-fuzz
	bash fuzz/run.sh build/fuzz $(FUZZ_SECONDS)

# The same for a fixed number of seeded mutations each, from the seeds and
# every crash ever found: the same inputs on every machine.
test-fuzz: build-fuzz
	bash fuzz/run.sh build/fuzz --runs=$(FUZZ_SMOKE_RUNS)
	if [ -x build/fuzz/fuzz/fuzz_rosbag ]; then bash fuzz/run.sh build/fuzz --runs=$(FUZZ_ROSBAG_RUNS) rosbag; fi

test-tsan: deps
	@cmake --preset $(PRESET_PREFIX)tsan >/dev/null
	@cmake --build build/tsan -j $(JOBS) --target $(foreach t,$(TSAN_TESTS),$(firstword $(subst :, ,$(t))))
	@set -e; for t in $(TSAN_TESTS); do bin=$${t%%:*}; filter=$${t#*:}; \
	  exe=./build/tsan/$$(cd build/tsan && find . -name $$bin -type f | head -1); \
	  n=$$($$exe --gtest_filter="$$filter" --gtest_list_tests | grep -c '^  ' || true); \
	  if [ "$$n" -eq 0 ]; then echo "tsan: $$bin: no test matches $$filter" >&2; exit 1; fi; \
	  echo "tsan: $$bin --gtest_filter=$$filter ($$n tests)"; \
	  TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1 \
	    $$exe --gtest_filter="$$filter" --gtest_brief=1; done

test: test-release test-asan test-fuzz

bench:
	@bash scripts/install-deps.sh --bench
	$(MAKE) build
	bash bench/run.sh build/release/bench

format:
	clang-format -i $$(git ls-files '*.h' '*.cc')

clean:
	rm -rf build
