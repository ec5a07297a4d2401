# Every target sets up .venv on first use; `make test` and `make table-vo` work on a fresh clone.
# Real dataset samples: $HARNESS_REAL_DATA, else ../shared/data/real beside the clone.
PY := .venv/bin/python
STAMP := .venv/.installed

.PHONY: setup test test-slow table-vo synth contact-sheet regress regress-update bench-metrics bench-vo clean-venv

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

# The main job: run (or resume) the VO experiment on the embedded synthetic suite and
# write its per-sequence table. The suite is generated on first use (outputs/).
table-vo: $(STAMP)
	$(PY) -m harness run-experiment configs/experiments/vo_synthetic.yaml --jobs 2 \
	    --summary reports/vo/synthetic_bench.md
	@echo "table: reports/vo/synthetic_bench.md"

synth: $(STAMP)
	$(PY) -m harness synth --variant tiny --out outputs/synthetic
	$(PY) -m harness synth --variant bench --out outputs/synthetic_bench --workers 2

# A grid of frames of every bench sequence, to look at (generates the suite if needed).
contact-sheet: $(STAMP)
	$(PY) -m harness synth --variant bench --out outputs/synthetic_bench --workers 2 \
	    --contact-sheet reports/synthetic/contact_sheet_bench.png

# Regression gate on the tiny synthetic suite against configs/regress/baseline.yaml.
regress: $(STAMP)
	$(PY) -m harness regress --baseline configs/regress/baseline.yaml --jobs 2

regress-update: $(STAMP)
	$(PY) -m harness regress --update --baseline configs/regress/baseline.yaml --jobs 2

bench-metrics: $(STAMP)
	$(PY) -m harness.bench.metrics --out reports/bench/metrics.md

bench-vo: $(STAMP)
	$(PY) -m harness.bench.vo --out reports/bench/vo.md

clean-venv:
	rm -rf .venv
