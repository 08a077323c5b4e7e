# The commands a user types. Each first installs missing Debian packages.
#   make run    build the annloc tool (Release) and run `annloc reproduce`: every
#               experiment on the built-in worlds and shipped logs, report in $(OUT)/report
#   make test   build Release and ASan+UBSan, run the whole test suite in both
#   make bench  build Release and run the benchmarks (annloc against libfann and the peers)
#   make install PREFIX=DIR   build Release and `cmake --install` it into DIR
# Set ANNLOC_WERROR=ON to turn warnings into errors (CI does).

JOBS ?= $(shell nproc)
OUT ?= out
PREFIX ?= /usr/local
PRESET_PREFIX := $(if $(filter ON 1 true,$(ANNLOC_WERROR)),ci-,)
RELEASE := $(PRESET_PREFIX)release
ASAN := $(PRESET_PREFIX)asan

.PHONY: all deps build build-asan build-tool run install test test-release test-asan bench format clean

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

test: test-release test-asan

bench:
	@bash scripts/install-deps.sh --bench
	$(MAKE) build
	bash bench/run.sh build/release/bench

format:
	clang-format -i $$(git ls-files '*.h' '*.cc')

clean:
	rm -rf build
