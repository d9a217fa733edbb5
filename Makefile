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
  libpng-dev libssl-dev libjpeg-dev \
  libgtest-dev libgmock-dev libbenchmark-dev \
  libtorch-dev libopenblas0-openmp \
  chromium slurm-wlm munge

.PHONY: all deps build demo test clean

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

# The demo needs only the executable (and the image module it loads), not
# the tests and benchmarks: that keeps a fresh `make demo` short.
demo: deps $(BUILD_DIR)/CMakeCache.txt
	cmake --build $(BUILD_DIR) -j$(JOBS) --target occbench occ_image_oiio
	$(OCCBENCH) demo --out $(DEMO_DIR)

test: build
	cd $(BUILD_DIR) && ctest --output-on-failure -j$(JOBS)

clean:
	rm -rf $(BUILD_DIR)
