# kinegraph — set-up, demo and tests on a fresh machine.
#   make demo   renders the example films into out/ and prints their paths
#   make test   runs the linter (ruff), then the whole test suite
# Both create .venv, install kinegraph with what the tests need, build the browser
# studio (web/, served by `kinegraph studio`) and (as root on Debian) install the
# system packages the GL backend, the format checkers and the browser tests use.

PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
PIP    := $(VENV)/bin/pip
STAMP  := $(VENV)/.installed
SYSTEM_STAMP := $(VENV)/.system-packages
NODE_STAMP := tools/node/node_modules/.installed

# Debian packages: EGL/Mesa for the GL backend (llvmpipe without a GPU); assimp,
# view3dscene, Open Inventor clients and a virtual X server for the format tests;
# Graphviz to draw storyboards; Chromium for the browser test of glTF exports (driven
# by Playwright with software WebGL).
DEBIAN_PACKAGES := libegl1 libegl-mesa0 libgl1-mesa-dri assimp-utils view3dscene \
                   inventor-clients xvfb xauth graphviz chromium

.PHONY: demo test lint install system-packages node-tools bench clean

install: $(STAMP)

$(STAMP): pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PIP) install --quiet --upgrade pip
	$(PIP) install --quiet -e '.[test,bench]'
	touch $@

system-packages: $(SYSTEM_STAMP)

$(SYSTEM_STAMP): Makefile | $(STAMP)
	@if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null; then \
	  missing=""; for p in $(DEBIAN_PACKAGES); do \
	    dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q 'install ok installed' || missing="$$missing $$p"; \
	  done; \
	  if [ -n "$$missing" ]; then \
	    echo "installing Debian packages:$$missing"; \
	    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $$missing >/dev/null; \
	  fi; \
	else \
	  echo "note: not root on Debian; skipping system packages (GL backend falls back to CPU)"; \
	fi
	touch $@

node-tools: $(NODE_STAMP)

$(NODE_STAMP): tools/node/package.json tools/node/package-lock.json
	cd tools/node && npm ci --no-audit --no-fund --silent
	touch $@

demo: install system-packages web
	$(PY) -m kinegraph.demo

# ruff (configured in pyproject.toml) runs first: a lint finding fails the tests.
LINT_PATHS := kinegraph tests benchmarks examples docs tools

lint: install
	$(VENV)/bin/ruff check $(LINT_PATHS)

test: install system-packages node-tools lint web web-check
	$(VENV)/bin/pytest -p no:cacheprovider

bench: install system-packages
	for b in benchmarks/*_bench.py; do echo "== $$b"; $(PY) $$b || exit 1; done

clean:
	rm -rf $(VENV) out .pytest_cache tools/node/node_modules

# ---- pyplasm, for comparing kinegraph.plasm with it (optional) --------------------
# pyplasm publishes wheels for Python 3.10 only. Where a working python3.10 exists,
# `make test` makes .venv310 with pyplasm, so tests/test_plasm_pyplasm.py also runs
# pyplasm live (under xvfb-run: pyplasm opens an X display when imported); without
# it the test compares with tests/fixtures/pyplasm_reference.json. A failed install
# only prints a note. `make pyplasm-reference` records that fixture again.
# python3.10 on PATH, else one pyenv installed (its shim may point elsewhere)
PYTHON310 ?= $(firstword $(shell for p in python3.10 $(wildcard $(HOME)/.pyenv/versions/3.10*/bin/python3.10); do \
               $$p -c 'import sys; assert sys.version_info[:2] == (3, 10)' 2>/dev/null && echo $$p; done) python3.10)
VENV310   := .venv310
PYPLASM_STAMP := $(VENV310)/.installed

.PHONY: pyplasm-venv pyplasm-reference

pyplasm-venv:
	@if $(PYTHON310) -c 'import sys; assert sys.version_info[:2] == (3, 10)' 2>/dev/null; then \
	  $(MAKE) --no-print-directory $(PYPLASM_STAMP) || echo "note: pyplasm not installed; the pyplasm test uses its fixture"; \
	else \
	  echo "note: no Python 3.10; the pyplasm test compares with its recorded fixture"; \
	fi

$(PYPLASM_STAMP):
	test -x $(VENV310)/bin/python || $(PYTHON310) -m venv $(VENV310)
	$(VENV310)/bin/pip install --quiet pyplasm==3.0.21 numpy scipy
	touch $@

pyplasm-reference: $(PYPLASM_STAMP) system-packages
	xvfb-run -a $(VENV310)/bin/python tools/pyplasm_reference.py pyplasm tests/fixtures/pyplasm_reference.json

test: pyplasm-venv

# --- PLaSM language fuzzing (not part of `make test`, which runs a short version) ---
# atheris, coverage-guided, 1,000,000 inputs seeded with the examples and toolboxes;
# any exception other than a PlasmError, a crash or a hang stops it with the input.
.PHONY: fuzz
fuzz: install
	$(PIP) install --quiet -e '.[fuzz]'
	$(PY) -m kinegraph.plasm.lang.fuzzing -runs=1000000 -max_len=4000 -timeout=20

# ---------------------------------------------------------------- the browser studio
# web/ (TypeScript, Vite, three.js, Yjs) builds into kinegraph/studio/static/, which
# `kinegraph studio` serves at / and /p/{id}. `make test` type-checks, lints and
# unit-tests it (web-check) before pytest, whose browser tests use the build.
WEB_DEPS    := web/node_modules/.installed
WEB_STAMP   := kinegraph/studio/static/.built
WEB_SOURCES := $(shell find web/src web/public -type f 2>/dev/null) \
               web/index.html web/vite.config.ts web/tsconfig.json web/eslint.config.js

.PHONY: web web-check web-clean

web: $(WEB_STAMP)

$(WEB_DEPS): web/package.json web/package-lock.json
	cd web && npm ci --no-audit --no-fund --silent
	touch $@

$(WEB_STAMP): $(WEB_DEPS) $(WEB_SOURCES)
	cd web && npm run build --silent
	touch $@

web-check: $(WEB_DEPS)
	npm --prefix web run check --silent
	npm --prefix web test --silent

web-clean:
	rm -rf web/node_modules kinegraph/studio/static
