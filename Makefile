# The two commands of the README:
#   make demo   installs what is missing, builds, and runs the main job on built-in defaults
#   make test   installs what is missing, builds, and runs the whole test suite
BUILD ?= build
JOBS  ?= $(shell nproc)
CMAKE_FLAGS ?=

.PHONY: all deps configure build test demo bench deb clean asan fuzz fuzz-build fuzz-smoke

all: build

deps:
	@scripts/install-deps.sh

configure: deps
	@cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS) > $(BUILD).configure.log 2>&1 || (cat $(BUILD).configure.log; exit 1)

build: configure
	@cmake --build $(BUILD) -j$(JOBS)

# The fuzz smoke runs first, so ctest's summary stays the last thing printed.
FUZZ_SMOKE ?= 1
test: build
	@if [ "$(FUZZ_SMOKE)" = 1 ]; then $(MAKE) --no-print-directory fuzz-smoke; fi
	@cd $(BUILD) && ctest --output-on-failure -j$(JOBS) --timeout 900

# The main job on the shipped demo config: the filter, S2C and the baselines,
# the tournament, the report and a video of one S2C game (minutes).
demo: build
	@$(BUILD)/app/s2c experiment --config assets/experiments/demo-planar.yaml --out runs/demo

# Benchmarks (not part of the tests): see docs/BENCHMARKS.md.
bench: build
	@for b in env walker nn filter console render; do $(BUILD)/app/s2c bench $$b || exit 1; done

# ASan + UBSan build and tests in build-asan/.
asan:
	@$(MAKE) test BUILD=build-asan FUZZ_SMOKE=0 CMAKE_FLAGS="-DS2C_SANITIZE=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo"

# libFuzzer targets (tests/fuzz/README.md): clang-14, ASan + UBSan, in
# $(FUZZ_BUILD)/. `make fuzz` runs each target for FUZZ_SECONDS, `make
# fuzz-smoke` for FUZZ_SMOKE_SECONDS (what `make test` runs); both print the
# inputs executed and the crashes per target and fail on any crash, with the
# reproducer's path. FUZZ_TARGETS picks targets (default: all).
FUZZ_BUILD ?= build-fuzz
FUZZ_SECONDS ?= 1200
FUZZ_SMOKE_SECONDS ?= 15
FUZZ_TARGETS ?=
fuzz-build: deps
	@cmake -S . -B $(FUZZ_BUILD) -DCMAKE_BUILD_TYPE=Release -DS2C_FUZZ=ON \
	  -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 > $(FUZZ_BUILD).configure.log 2>&1 \
	  || (cat $(FUZZ_BUILD).configure.log; exit 1)
	@cmake --build $(FUZZ_BUILD) -j$(JOBS) --target fuzz_all
fuzz: fuzz-build
	@tests/fuzz/run.sh $(FUZZ_BUILD) $(FUZZ_SECONDS) $(FUZZ_TARGETS)
# The smoke run explores with a fixed seed (FUZZ_SMOKE_SEED), so CI does the
# same search each time; `make fuzz` searches anew on every run.
FUZZ_SMOKE_SEED ?= 1
fuzz-smoke: fuzz-build
	@FUZZ_SEED=$(FUZZ_SMOKE_SEED) tests/fuzz/run.sh $(FUZZ_BUILD) $(FUZZ_SMOKE_SECONDS) $(FUZZ_TARGETS)

# Debian package (docs/PACKAGING.md): its own build folder, portable code (no
# -march=native), installed under /usr so the compiled-in asset path is the
# package's; no tests built. The .deb lands in $(DEB_BUILD)/.
DEB_BUILD ?= build-deb
deb:
	@$(MAKE) --no-print-directory build BUILD=$(DEB_BUILD) \
	  CMAKE_FLAGS="-DCMAKE_INSTALL_PREFIX=/usr -DS2C_NATIVE=OFF -DS2C_BUILD_TESTS=OFF $(CMAKE_FLAGS)"
	@cd $(DEB_BUILD) && cpack -G DEB

clean:
	rm -rf $(BUILD) $(BUILD).configure.log
