# The commands a user types. Each first installs missing Debian packages.
#   make run    build (Release) and run the main job: `annloc reproduce` on the built-in worlds
#   make test   build Release and ASan+UBSan, run the whole test suite in both
#   make bench  build Release and run the benchmarks (annloc against libfann and the peers)
# Set ANNLOC_WERROR=ON to turn warnings into errors (CI does).

JOBS ?= $(shell nproc)
OUT ?= out
PRESET_PREFIX := $(if $(filter ON 1 true,$(ANNLOC_WERROR)),ci-,)
RELEASE := $(PRESET_PREFIX)release
ASAN := $(PRESET_PREFIX)asan

.PHONY: all deps build build-asan run test test-release test-asan bench format clean

all: build

deps:
	@bash scripts/install-deps.sh

build: deps
	@cmake --preset $(RELEASE) >/dev/null
	@cmake --build build/release -j $(JOBS)

build-asan: deps
	@cmake --preset $(ASAN) >/dev/null
	@cmake --build build/asan -j $(JOBS)

run: build
	./build/release/apps/annloc reproduce -o $(OUT)
	@echo "report: $(OUT)/report/index.html"

test-release: build
	cd build/release && ctest --output-on-failure -j $(JOBS) --timeout 900

test-asan: build-asan
	cd build/asan && ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 \
	  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
	  ctest --output-on-failure -j $(JOBS) --timeout 1800

test: test-release test-asan

bench:
	@bash scripts/install-deps.sh --bench
	$(MAKE) build
	bash bench/run.sh build/release/bench

format:
	clang-format -i $$(git ls-files '*.h' '*.cc')

clean:
	rm -rf build
