# Two entry points on a fresh machine: `make demo` and `make test`.
# Both create .venv (once) and install torch 2.13.0 (CPU build) in the same pip call as
# the project, so pip never resolves a CUDA torch.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
TORCH := torch==2.13.0

.PHONY: demo test test-all lint bench serve browser clean-venv

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip
	$(BIN)/pip install -q $(TORCH) -e '.[test]'
	touch $(STAMP)

demo: $(STAMP)
	$(BIN)/igprm demo --out out/demo.png

# Headless Chromium for tests/test_browser.py (Debian package, needs root or sudo; the
# browser test is skipped with its reason where no chromium is installed). .ci/run calls it.
browser:
	@command -v chromium >/dev/null || { SUDO=$$([ "$$(id -u)" -eq 0 ] || echo sudo); \
		$$SUDO apt-get update -q && \
		$$SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends chromium; }

test: $(STAMP)
	$(BIN)/python -m pytest

test-all: $(STAMP)
	$(BIN)/python -m pytest -m ''

lint: $(STAMP)
	$(BIN)/ruff check src tests tools benchmarks

bench: $(STAMP)
	$(BIN)/igprm bench planning

serve: $(STAMP)
	$(BIN)/igprm serve

clean-venv:
	rm -rf $(VENV)
