# Two entry points: `make run` (set up, then the paper3 experiment) and `make test` (every test).
VENV    ?= .venv
PY      := $(VENV)/bin/python
BUILD   ?= build/cpp
JOBS    ?= 2
# ccache hashes the paths below this folder relative to the build folder, so build/cpp and build/py
# share the core's objects (same flags) instead of compiling them twice. It also hashes the compiler's
# name: every tree gets the one in CXX (make's default g++, the one scikit-build-core picks), not
# CMake's default c++.
export CCACHE_BASEDIR ?= $(CURDIR)
export CXX
APT_PACKAGES := build-essential cmake ninja-build ccache python3-venv python3-dev \
  libeigen3-dev liborocos-kdl-dev liburdfdom-dev libyaml-cpp-dev libgtest-dev libbenchmark-dev libcli11-dev zlib1g-dev iproute2

.PHONY: run test deps python cpp ctest pytest examples sanitize bench stubs wheel clean

run: python
	$(VENV)/bin/psofnn reproduce --out results

# The C++ is built once for the tests (build/cpp) and once as the wheel (build/py); pytest runs against
# the repaired wheel installed in the venv.
test: ctest pytest examples

ctest: cpp
	ctest --test-dir $(BUILD) --output-on-failure -j$(JOBS)

# On $(JOBS) workers, one test module per worker (module fixtures are built once); then the tests
# marked serial, alone.
PYTEST := PSOFNN_RT=$(abspath $(BUILD))/cpp/apps/psofnn_rt $(PY) -m pytest
pytest: cpp python $(VENV)/.ray $(VENV)/.mujoco
	$(PYTEST) -n $(JOBS) --dist loadscope -m "not serial"
	$(PYTEST) -m serial

deps: .stamps/apt $(VENV)/.deps

.stamps/apt:
	@missing=""; for p in $(APT_PACKAGES); do dpkg -s $$p >/dev/null 2>&1 || missing="$$missing $$p"; done; \
	if [ -n "$$missing" ]; then \
	  SUDO=$$( [ "$$(id -u)" = 0 ] || echo sudo ); \
	  echo "installing Debian packages:$$missing"; \
	  $$SUDO apt-get update && DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y $$missing; \
	fi
	@mkdir -p .stamps && touch $@

# Build tools pinned so the committed .pyi stubs (make stubs) stay reproducible.
$(VENV)/.deps: .stamps/apt pyproject.toml Makefile
	test -x $(PY) || python3 -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q scikit-build-core==1.2.0 pybind11==3.1.0 pybind11-stubgen==3.0.0 numpy==2.4.6 \
	  cmake ninja pyyaml matplotlib tqdm pytest pytest-xdist auditwheel patchelf
	touch $@

# Ray (the [ray] extra) only for the tests of the Ray engine: the wheel and `make run` do not need it.
# It has no wheel for every Python; without it only the Ray tests are skipped.
$(VENV)/.ray: $(VENV)/.deps
	$(PY) -m pip install -q 'ray>=2.52' || echo "warning: Ray could not be installed; tests/python/test_ray.py will be skipped"
	touch $@

# MuJoCo (the [mujoco] extra) only for the tests of psofnn.mujoco_plant; without it they are skipped.
$(VENV)/.mujoco: $(VENV)/.deps
	$(PY) -m pip install -q 'mujoco>=4.1' || echo "warning: MuJoCo could not be installed; tests/python/test_mujoco_plant.py will be skipped"
	touch $@

# The venv's psofnn is the repaired wheel, the one users install.
python: wheel
	$(PY) -m pip install -q --no-deps --force-reinstall dist/psofnn-*.whl

# The benchmarks are built by `make bench` only (no test runs them).
cpp: deps
	PATH=$(abspath $(VENV))/bin:$$PATH cmake -S . -B $(BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release \
	  -DPSOFNN_BUILD_TESTS=ON -DPSOFNN_BUILD_APPS=ON $(CMAKE_ARGS)
	PATH=$(abspath $(VENV))/bin:$$PATH cmake --build $(BUILD) -j$(JOBS)

# A wheel that installs without apt: auditwheel copies the libraries it links (KDL, urdfdom, yaml-cpp,
# libgomp, ...) into psofnn.libs, points the extension's and psofnn_rt's RPATH at them and tags it manylinux.
# dist/raw keeps the wheel as pip builds it from the source tree (`pip install .` installs that one).
wheel: deps
	rm -rf dist
	$(PY) -m pip wheel -q --no-build-isolation --no-deps -w dist/raw .
	PATH=$(abspath $(VENV))/bin:$$PATH $(VENV)/bin/auditwheel repair -w dist dist/raw/psofnn-*.whl
	@ls dist/*.whl

examples: cpp python
	$(BUILD)/examples/robot_basics
	for example in examples/*.py; do echo "== $$example"; MPLBACKEND=Agg $(PY) $$example || exit 1; done

# Every C++ test under ASan + UBSan: the tree builds only what ctest runs. -O1 -g1 as the sanitizers'
# authors advise (line tables name the line of each report): half the compile time of -O2 -g.
sanitize: deps
	PATH=$(abspath $(VENV))/bin:$$PATH cmake -S . -B build/asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	  "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG" \
	  -DPSOFNN_SANITIZE=ON -DPSOFNN_BUILD_TESTS=ON -DPSOFNN_BUILD_APPS=ON -DPSOFNN_BUILD_EXAMPLES=OFF
	PATH=$(abspath $(VENV))/bin:$$PATH cmake --build build/asan -j$(JOBS)
	ASAN_OPTIONS=detect_leaks=0 UBSAN_OPTIONS=print_stacktrace=1 ctest --test-dir build/asan --output-on-failure -j$(JOBS)

bench: CMAKE_ARGS += -DPSOFNN_BUILD_BENCHMARKS=ON
bench: cpp python
	$(PY) benchmarks/run_all.py $(BUILD)

stubs: python
	$(VENV)/bin/pybind11-stubgen psofnn._core -o python --numpy-array-use-type-var

clean:
	rm -rf build .stamps $(VENV) results
