# make install : system packages (Debian), .venv/, and affordpcl built and installed into it
# make demo    : the main job on the built-in default scene
# make test    : the C++ suite (ctest), the Python suite (pytest) and the linter (ruff)
# make bench   : the benchmarks (installs the optional Open3D baseline)
# make mutation: mutation testing of core Python modules (installs cosmic-ray; slow, about 1 h)
VENV    := .venv
PY      := $(VENV)/bin/python
BUILD   := build/cmake
SOURCES := $(shell find cpp bindings python -type f -not -name '*.pyc') CMakeLists.txt pyproject.toml
# --no-build-isolation and a fixed build dir keep rebuilds incremental; the same
# build dir also holds the C++ tests that `make test` runs with ctest.
PIP_BUILD := --no-build-isolation -C build-dir=$(BUILD) -C cmake.define.AFFORDPCL_BUILD_TESTS=ON
# Each step of `make install` announces itself with the time ("==> 21:40:02 ..."), so that a
# log shows where it is and how long each step took. The long step, compiling the C++ core,
# runs pip -v: its log is pip's one line per package plus CMake's configuration and one
# Ninja line per compiled file ("[12/40] Building CXX object ...").
step = @printf '==> %s %s\n' "$$(date +%H:%M:%S)" "$(1)"

.PHONY: install demo test ctest pytest lint bench mutation clean
install: $(VENV)/.installed

$(VENV)/.system-deps: scripts/install-system-deps.sh
	$(call step,Debian packages the C++ core builds against (scripts/install-system-deps.sh))
	bash scripts/install-system-deps.sh
	@mkdir -p $(VENV) && touch $@

$(VENV)/bin/python:
	$(call step,virtual environment $(VENV)/)
	python3 -m venv $(VENV)

$(VENV)/.installed: $(VENV)/bin/python $(VENV)/.system-deps $(SOURCES)
	$(call step,pip and the build tools (scikit-build-core pybind11 cmake ninja))
	$(PY) -m pip install --upgrade pip
	$(PY) -m pip install "scikit-build-core>=0.10" "pybind11>=2.12" cmake ninja
	$(call step,affordpcl: its dependencies then the C++ core (compiling takes minutes))
	$(PY) -m pip install -v $(PIP_BUILD) ".[test]"
	touch $@
	$(call step,installed: $(VENV)/bin/affordpcl)

demo: install
	$(VENV)/bin/affordpcl demo

ctest: install
	$(VENV)/bin/cmake --build $(BUILD) --target affordpcl_tests
	$(VENV)/bin/ctest --test-dir $(BUILD) --output-on-failure

pytest: install
	cd tests && PYTHONHASHSEED=0 ../$(VENV)/bin/python -m pytest -q -p no:cacheprovider

# The rules and the formatting style are pyproject.toml's [tool.ruff].
lint: install
	$(VENV)/bin/ruff check python tests benchmarks
	$(VENV)/bin/ruff format --check python tests benchmarks

test: lint ctest pytest

bench: install
	$(call step,the benchmarks' extra dependencies (Open3D))
	$(PY) -m pip install $(PIP_BUILD) ".[test,bench]"
	$(PY) benchmarks/perception.py

# Not part of `make test`: each mutant is one pytest run (benchmarks/README.md, "Mutation testing").
mutation: install
	$(PY) -m pip install -q $(PIP_BUILD) ".[test,mutation]"
	$(PY) scripts/mutation.py

clean:
	rm -rf build $(VENV)
