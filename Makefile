# Every target sets up .venv on first use; `make test` and `make table-vo` work on a fresh clone.
# Real dataset samples: $HARNESS_REAL_DATA, else ../shared/data/real beside the clone.
PY := .venv/bin/python
STAMP := .venv/.installed

.PHONY: setup test test-slow table-vo bench-metrics clean-venv

setup: $(STAMP)

# libusb is a system library open3d needs at import time (Debian package libusb-1.0-0).
$(STAMP): requirements.txt requirements-dev.txt constraints.txt pyproject.toml
	@ldconfig -p | grep -q libusb-1.0 || { \
	  echo "installing libusb-1.0-0 (needed by open3d)"; \
	  SUDO=$$( [ "$$(id -u)" = 0 ] || echo sudo ); \
	  $$SUDO apt-get update -qq && $$SUDO apt-get install -y -qq libusb-1.0-0 >/dev/null; }
	python3 -m venv .venv
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -c constraints.txt -r requirements.txt -r requirements-dev.txt
	$(PY) -m pip install -q --no-deps -e .
	touch $(STAMP)

test: $(STAMP)
	$(PY) -m pytest

test-slow: $(STAMP)
	$(PY) -m pytest -m slow

bench-metrics: $(STAMP)
	$(PY) -m harness.bench.metrics --out reports/bench/metrics.md

clean-venv:
	rm -rf .venv
