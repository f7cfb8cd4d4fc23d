# rigc: `make demo` installs and compiles an example; `make test` installs and runs the tests.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

VALIDATOR := tests/gltf_validator/node_modules/gltf-validator/package.json

.PHONY: install demo test lint format bench test-dcc test-browser clean gltf-validator

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e '.[dev]'
	$(BIN)/python -m compileall -q rigc
	touch $(STAMP)

# rigc's modules byte-compiled (an editable install does not, and PYTHONDONTWRITEBYTECODE, set on
# these machines, would compile them again on every start: ~150 ms of a `rigc compile`);
# compileall redoes only the files changed since.
install: $(STAMP)
	$(BIN)/python -m compileall -q rigc

demo: $(STAMP)
	mkdir -p build
	$(BIN)/rigc validate examples/*.yaml
	$(BIN)/rigc compile examples/biped.yaml -o build/biped.usda -o build/biped.obj
	$(BIN)/rigc info examples/biped.yaml

# The Khronos glTF-Validator, run offline under Node by tests/test_gltf.py.
$(VALIDATOR): tests/gltf_validator/package.json tests/gltf_validator/package-lock.json
	cd tests/gltf_validator && npm install --no-audit --no-fund
	touch $@

gltf-validator: $(VALIDATOR)

test: $(STAMP) $(VALIDATOR)
	$(BIN)/pytest -q

lint: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .
	$(BIN)/lint-imports

format: $(STAMP)
	$(BIN)/ruff format .
	$(BIN)/ruff check --fix .

# Blender as a test client: bpy 5.0.1 (Python 3.11) in its own venv; tests/test_dcc.py drives it.
DCC_VENV := .venv-dcc
DCC_STAMP := $(DCC_VENV)/.installed

$(DCC_STAMP): tests/dcc/requirements.txt
	python3.11 -m venv $(DCC_VENV)
	$(DCC_VENV)/bin/pip install --quiet --upgrade pip
	$(DCC_VENV)/bin/pip install --quiet -r tests/dcc/requirements.txt
	touch $(DCC_STAMP)

test-dcc: $(STAMP) $(DCC_STAMP)
	$(BIN)/pytest -m dcc -q

# `rigc view` in headless Chromium (Debian's chromium package, /usr/lib/chromium/chromium) through
# Playwright from PyPI; tests/test_view_browser.py. Never `playwright install`: it downloads browsers.
test-browser: $(STAMP)
	timeout 900 $(BIN)/pytest -m browser -q

bench: $(STAMP)
	$(BIN)/python bench/run.py

clean:
	rm -rf build .pytest_cache tests/gltf_validator/node_modules
