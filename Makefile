# The two front-door commands (README): `make demo` and `make test`.
# Each installs whatever Debian packages are missing (as root), configures a
# Release build once, builds incrementally, then runs the demo or every test.

BUILD_DIR ?= build
JOBS ?= $(shell nproc 2>/dev/null || echo 2)
OCCBENCH := $(BUILD_DIR)/apps/occbench/occbench
DEMO_DIR ?= occbench-demo

APT_PACKAGES := build-essential cmake ninja-build pkg-config git \
  libembree-dev libassimp-dev assimp-testmodels libopenimageio-dev \
  libeigen3-dev libopencv-dev libcgal-dev libgmp-dev libmpfr-dev \
  libceres-dev libtbb-dev nlohmann-json3-dev libcli11-dev \
  libpng-dev libdeflate-dev libssl-dev libjpeg-dev \
  libgtest-dev libgmock-dev libbenchmark-dev \
  libtorch-dev libopenblas0-openmp clang-format \
  chromium slurm-wlm munge

.PHONY: all deps build demo test fuzz test-sanitize format clean

all: build

# dpkg-query lists what is missing; apt-get runs only when something is.
deps:
	@missing=$$(for p in $(APT_PACKAGES); do \
	  dpkg-query -W -f='$${Status}\n' $$p 2>/dev/null | grep -q '^install ok installed$$' || echo $$p; \
	done); \
	if [ -n "$$missing" ]; then \
	  echo "installing:" $$missing; \
	  if [ "$$(id -u)" != 0 ]; then echo "error: run as root to install packages: $$missing" >&2; exit 1; fi; \
	  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends $$missing; \
	fi

# Ninja rather than Makefiles: it compiles a target's objects while the
# libraries it links are still linking, which keeps both cores busy to the
# end (a fresh build of the demo's executable: 8.4 min against about 9.5).
$(BUILD_DIR)/CMakeCache.txt:
	cmake -S . -B $(BUILD_DIR) -G Ninja -DCMAKE_BUILD_TYPE=Release

build: deps $(BUILD_DIR)/CMakeCache.txt
	cmake --build $(BUILD_DIR) -j$(JOBS)

# The demo needs only the executable (and the modules it loads: building it
# builds them), not the tests and benchmarks: that keeps a fresh `make demo`
# short.
demo: deps $(BUILD_DIR)/CMakeCache.txt
	cmake --build $(BUILD_DIR) -j$(JOBS) --target occbench
	$(OCCBENCH) demo --out $(DEMO_DIR)

test: build
	cd $(BUILD_DIR) && ctest --output-on-failure -j$(JOBS)

# Fuzzing (TESTING.md): libFuzzer targets of fuzz/ built with clang in their
# own folder, every object compiled with ASan + UBSan and libFuzzer's
# coverage, each target then run for FUZZ_SECONDS (wall clock; FUZZ_CPU=1
# counts CPU seconds instead). New inputs stay in $(FUZZ_DIR)/fuzz-corpus/,
# findings go to $(FUZZ_DIR)/fuzz-artifacts/. `make test` runs every target
# over its seed corpus once, without clang (fuzz_smoke.* in ctest).
FUZZ_DIR ?= build-fuzz
FUZZ_SECONDS ?= 60
FUZZ_TARGETS ?= fuzz_json fuzz_config fuzz_detections fuzz_estimates \
  fuzz_results fuzz_png fuzz_mesh fuzz_tga
FUZZ_CXX ?= clang++-14
SAN_FLAGS := -fsanitize=address,undefined -fno-sanitize-recover=undefined \
  -fno-omit-frame-pointer
FUZZ_FLAGS := -fsanitize=fuzzer-no-link $(SAN_FLAGS)

$(FUZZ_DIR)/CMakeCache.txt:
	cmake -S . -B $(FUZZ_DIR) -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	  -DCMAKE_CXX_COMPILER=$(FUZZ_CXX) -DOCC_FUZZ=ON \
	  "-DCMAKE_CXX_FLAGS=$(FUZZ_FLAGS)" \
	  "-DCMAKE_EXE_LINKER_FLAGS=-fsanitize=address,undefined" \
	  "-DCMAKE_SHARED_LINKER_FLAGS=-fsanitize=address,undefined"

fuzz: deps $(FUZZ_DIR)/CMakeCache.txt
	cmake --build $(FUZZ_DIR) -j$(JOBS) --target occ_fuzz_targets
	fuzz/run.sh $(FUZZ_DIR) $(FUZZ_SECONDS) $(if $(FUZZ_CPU),--cpu) $(FUZZ_TARGETS)

# The whole suite under AddressSanitizer and UndefinedBehaviorSanitizer (gcc,
# its own folder, -O1 with debug lines): every ctest test, the fuzz smoke
# runs included, must pass with no report (TESTING.md).
# intercept_tls_get_addr=0: gcc 12's LeakSanitizer, tracking the dynamic TLS
# of dlopen'ed modules through __tls_get_addr, lists a bogus block on Debian
# 12's glibc (seen: "DTLS 26 at 0x73af-0x0008000084b1") and its leak check
# then dies at exit ("Tracer caught signal 11", status 134; some `generate`
# runs: which module's block, not found). Without it dynamic TLS is no root:
# that can only add reports (a block held there alone), never hide a leak;
# static TLS, stacks, globals and the heap are still scanned (TESTING.md).
ASAN_DIR ?= build-asan
ASAN_ENV := ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=0:intercept_tls_get_addr=0 \
  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  LSAN_OPTIONS=suppressions=$(CURDIR)/fuzz/lsan.supp:print_suppressions=0

# EIGEN_MALLOC_ALREADY_ALIGNED=1: Eigen takes glibc's malloc as 16-byte
# aligned except under ASan (__SANITIZE_ADDRESS__), where it stores an offset
# before each block (handmade_aligned_malloc). Debian's libceres.a (Eigen
# inlined, not instrumented) keeps the plain-malloc copy of the inline
# Eigen::internal::aligned_malloc, which the linker may pick for our code
# too: our handmade_aligned_free then read 8 bytes before a plain block
# (heap-buffer-overflow in mvee2d.cc under `detect`). One convention for the
# whole program, the one the Release build and libceres.a use; Eigen's own
# assertion (on here: no NDEBUG) checks that ASan's malloc is 16-aligned.
ASAN_CXX_FLAGS := $(SAN_FLAGS) -DEIGEN_MALLOC_ALREADY_ALIGNED=1

$(ASAN_DIR)/CMakeCache.txt:
	cmake -S . -B $(ASAN_DIR) -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	  "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1" \
	  "-DCMAKE_CXX_FLAGS=$(ASAN_CXX_FLAGS)" \
	  "-DCMAKE_EXE_LINKER_FLAGS=$(SAN_FLAGS)" \
	  "-DCMAKE_SHARED_LINKER_FLAGS=$(SAN_FLAGS)"

# SANITIZE_CTEST_ARGS passes ctest a selection (-R REGEX, -E REGEX); empty,
# the default, runs every test.
SANITIZE_CTEST_ARGS ?=
test-sanitize: deps $(ASAN_DIR)/CMakeCache.txt
	cmake --build $(ASAN_DIR) -j$(JOBS)
	cd $(ASAN_DIR) && $(ASAN_ENV) ctest --output-on-failure -j$(JOBS) $(SANITIZE_CTEST_ARGS)

# PREFIX/bin/occbench and the modules it loads, PREFIX/lib/occbench/*.so
# (found relative to the executable: the installed tree can be moved).
PREFIX ?= /usr/local
install: deps $(BUILD_DIR)/CMakeCache.txt
	cmake --build $(BUILD_DIR) -j$(JOBS) --target occbench
	cmake --install $(BUILD_DIR) --prefix $(PREFIX)

# Rewrites every C++ file as .clang-format says (make test's format_check
# fails on a file that this would change).
format:
	git ls-files '*.cc' '*.h' | xargs clang-format -i

clean:
	rm -rf $(BUILD_DIR) $(FUZZ_DIR) $(ASAN_DIR)
