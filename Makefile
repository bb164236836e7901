# kinegraph — set-up, demo and tests on a fresh machine.
#   make demo   renders the example films into out/ and prints their paths
#   make test   runs the linter (ruff), then the whole test suite
# Both create .venv, install kinegraph with what the tests need, and (as root on
# Debian) the system packages the GL backend and the format checkers use.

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

demo: install system-packages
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
