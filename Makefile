# Every target sets up .venv on first use; `make test` and `make table-vo` work on a fresh clone.
# Real dataset samples: $HARNESS_REAL_DATA, else ../shared/data/real beside the clone.
PY := .venv/bin/python
STAMP := .venv/.installed

.PHONY: setup test test-busy fault-table lint test-slow table-vo table-vo-bench table-slam table-ablation table-ablation-biased table-efficiency table-depth table-paper table-real \
	figures report-index site site-screenshots synth contact-sheet regress regress-update bench-metrics bench-vo bench-ladder bench-real bench-stability sweep-priors clean-venv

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

# Static checks: ruff (pyflakes, import order) and the import-linter layer contracts of
# pyproject.toml, read from the installed layout (the three folders as romeo_harness.*).
LINT_TREE := build/lint
lint: $(STAMP)
	$(PY) -m ruff check .
	rm -rf $(LINT_TREE) && mkdir -p $(LINT_TREE)/romeo_harness
	cp -r harness/. $(LINT_TREE)/romeo_harness/
	cp -r datasets $(LINT_TREE)/romeo_harness/datasets
	cp -r methods $(LINT_TREE)/romeo_harness/methods
	cd $(LINT_TREE) && PYTHONPATH=. $(CURDIR)/.venv/bin/lint-imports $(CURDIR)/pyproject.toml

# The suite beside one CPU-burning process per core: no test may depend on how busy the
# machine is (about twice make test's time on 2 cores).
test-busy: $(STAMP)
	$(PY) tests/run_busy.py -- $(PY) -m pytest

# Run the fault corpus of the run path (tests/faults) and write its table (under a minute).
fault-table: $(STAMP)
	$(PY) tests/faults/write_table.py reports/reliability/fault_corpus.md

test-slow: $(STAMP)
	$(PY) -m pytest -m slow

# The main job: run (or resume) the VO experiment and write the paper-layout VO table
# (reports/tables/vo_*.{md,tex,csv}), its figures and 3D outputs, and the report index.
# Default: the embedded synthetic suite (generated on first use under outputs/). With
# DATA_ROOT=/path (holding kitti/, four_seasons/, ... in native layouts) the real
# benchmark runs (configs/experiments/vo_paper.yaml) and the published rows stand beside.
TABLES := reports/tables
SITE := $(PY) -m harness site
ifdef DATA_ROOT
VO_EXPERIMENT := configs/experiments/vo_paper.yaml
VO_OUT := outputs/vo_paper
VO_NAME := vo_paper
VO_PAPER_ROWS := --with-paper
else
VO_EXPERIMENT := configs/experiments/vo_synthetic.yaml
VO_OUT := outputs/vo_synthetic
VO_NAME := vo_synthetic
VO_PAPER_ROWS :=
endif

table-vo: $(STAMP)
ifndef DATA_ROOT
	$(PY) -m harness synth --variant bench --out outputs/synthetic_bench --workers 2
endif
	$(PY) -m harness run-experiment $(VO_EXPERIMENT) --jobs 2 --summary reports/vo/$(VO_NAME)_sequences.md
	$(PY) -m harness table vo --records $(VO_OUT) --out $(TABLES) --name $(VO_NAME) $(VO_PAPER_ROWS)
	$(PY) -m harness figures --store $(VO_OUT) --out reports/vo/figures
ifndef DATA_ROOT
	$(PY) -m harness export --out $(VO_OUT)/exports/tum_office_romeo_vo \
	    --record $(VO_OUT)/runs/tum_rgbd/rgbd_dataset_freiburg1_synth_office/romeo_vo/trial_0
endif
	$(PY) -m harness report-index
	$(SITE)
	@echo "table: $(TABLES)/$(VO_NAME).md (per sequence: reports/vo/$(VO_NAME)_sequences.md)"

# The full synthetic benchmark: all eleven sequences (about 8 minutes on 2 idle cores).
table-vo-bench: $(STAMP)
	$(PY) -m harness synth --variant bench --out outputs/synthetic_bench --workers 2
	$(PY) -m harness run-experiment configs/experiments/vo_synthetic_bench.yaml --jobs 2 \
	    --summary reports/vo/vo_synthetic_bench_sequences.md
	$(PY) -m harness table vo --records outputs/vo_synthetic_bench --out $(TABLES) --name vo_synthetic_bench
	$(PY) -m harness figures --store outputs/vo_synthetic_bench --out reports/vo/figures_bench
	$(PY) -m harness report-index
	$(SITE)

# SLAM: DROID-SLAM (this engine + global BA) and RoMeO-SLAM on the synthetic suite.
table-slam: $(STAMP)
	$(PY) -m harness run-experiment configs/experiments/slam_synthetic.yaml --jobs 2 \
	    --summary reports/slam/slam_synthetic_sequences.md
	$(PY) -m harness table slam --records outputs/slam_synthetic --out $(TABLES) --name slam_synthetic
	$(PY) -m harness report-index
	$(SITE)

# The ablation, with badly biased ORACLE priors on the 4Seasons sequences.
table-ablation: $(STAMP)
	$(PY) -m harness run-experiment configs/experiments/ablation_synthetic.yaml --jobs 2 \
	    --summary reports/ablation/ablation_synthetic_sequences.md
	$(PY) -m harness table ablation --records outputs/ablation_synthetic --out $(TABLES) \
	    --name ablation_synthetic
	$(PY) -m harness report-index
	$(SITE)

# The same ablation with a consistent 1.5x global scale bias on 4Seasons instead.
table-ablation-biased: $(STAMP)
	$(PY) -m harness run-experiment configs/experiments/ablation_synthetic_biased.yaml --jobs 2 \
	    --summary reports/ablation/ablation_synthetic_biased_sequences.md
	$(PY) -m harness table ablation --records outputs/ablation_synthetic_biased --out $(TABLES) \
	    --name ablation_synthetic_biased
	$(PY) -m harness report-index
	$(SITE)

# FPS of DROID-VO, RoMeO-VO and RoMeO-VO-fast, one job at a time (the machine is named
# in the table's provenance).
table-efficiency: $(STAMP)
	$(PY) -m harness run-experiment configs/experiments/efficiency_synthetic.yaml --jobs 1 \
	    --summary reports/efficiency/efficiency_synthetic_sequences.md
	$(PY) -m harness table efficiency --records outputs/efficiency_synthetic --out $(TABLES) \
	    --name efficiency_synthetic --methods droid_vo,romeo_vo,romeo_vo_fast
	$(PY) -m harness report-index
	$(SITE)

# Mono depth priors compared (RoMeO without MVS): ORACLE noise profiles, and the learned
# models where their weights are present (else `--`).
table-depth: $(STAMP)
	$(PY) -m harness run-experiment configs/experiments/depth_synthetic.yaml --jobs 2
	$(PY) -m harness table depth --records outputs/depth_synthetic --out $(TABLES) --name depth_synthetic
	$(PY) -m harness report-index
	$(SITE)

# VO on every real sequence with ground truth under the shared data (read in place):
# DROID-VO (DIS), DROID-VO (XFeat), RoMeO-VO with the sensor depth prior (TUM-RGBD only)
# and constant_velocity, one job at a time so FPS is this machine's, resumable in
# outputs/real -> reports/real/real.{md,tex,csv} with its goals, and trajectory figures.
HARNESS_SHARED_DATA ?= $(CURDIR)/../shared/data
table-real: $(STAMP)
	HARNESS_SHARED_DATA=$(HARNESS_SHARED_DATA) $(PY) -m harness run-experiment \
	    configs/experiments/real.yaml --jobs 1 --summary reports/real/real_sequences.md
	$(PY) -m harness table real --records outputs/real --out reports/real --name real
	$(PY) -m harness figures --store outputs/real --out reports/real/figures
	$(PY) -m harness report-index
	$(SITE)
	@echo "table: reports/real/real.md (per sequence: reports/real/real_sequences.md)"

# The paper's main tables regenerated from its own per-sequence appendix numbers, and the
# list of places where the paper's numbers disagree with each other.
table-paper: $(STAMP)
	$(PY) -m harness table vo --records PAPER --out $(TABLES) --with-paper
	$(PY) -m harness table slam --records PAPER --out $(TABLES) --with-paper
	$(PY) -m harness table paper-check
	$(PY) -m harness report-index
	$(SITE)

figures: $(STAMP)
	$(PY) -m harness figures --store $(VO_OUT) --out reports/vo/figures
	$(PY) -m harness report-index
	$(SITE)

report-index: $(STAMP)
	$(PY) -m harness report-index
	$(SITE)

# The browsable HTML report: reports/site/index.html (every table, sortable) and a page
# per experiment (per-sequence rows, figures, 3D outputs); no server or network needed to
# open it. Every report target above ends with it.
site: $(STAMP)
	$(SITE)

# The same, and the committed screenshots reports/site/screenshots/*.png, taken in headless
# Chromium (Debian's chromium package, driven by Playwright; no browser download).
site-screenshots: $(STAMP)
	$(SITE) --screenshots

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

# The VO engine's correctness ladder: DROID-VO with exact ORACLE flow, noisy ORACLE flow and
# DIS beside constant_velocity on all eleven bench sequences, two at a time: reports/bench/ladder.md (~7 min on an idle machine).
bench-ladder: $(STAMP)
	$(PY) -m harness synth --variant bench --out outputs/synthetic_bench --workers 2
	OMP_NUM_THREADS=1 $(PY) -m romeo_harness.bench.ladder --jobs 2 --out reports/bench/ladder.md

# `python -m harness evaluate` against evo's three commands as fresh processes (and both in
# one process), on a generated 100k-pose pair and KITTI 00: reports/bench/metrics.md (~4 min).
bench-metrics: $(STAMP)
	$(PY) -m romeo_harness.bench.metrics --out reports/bench/metrics.md

bench-vo: $(STAMP)
	$(PY) -m romeo_harness.bench.vo --out reports/bench/vo.md

# Rung 5 of the ladder: DROID-VO (DIS and XFeat) beside constant_velocity on the real
# sequences with ground truth under ../shared/data (KITTI 00 0-149, TUM fr3/teddy, TUM
# fr1/rpy): reports/bench/real.md (~4 min).
bench-real: $(STAMP)
	$(PY) -m romeo_harness.bench.real --out reports/bench/real.md

# The bench VO table made under torch threads 1 and 2 and under two OpenBLAS kernels, every
# cell compared: reports/bench/stability.md (~40 min: three runs of the bench experiment).
bench-stability: $(STAMP)
	$(PY) -m harness synth --variant bench --out outputs/synthetic_bench --workers 2
	$(PY) -m romeo_harness.bench.stability --out reports/bench/stability.md

# RoMeO's claim on corrupted priors: five corruption kinds x four severities x RoMeO-VO,
# always-regularise and no-regularisation (no depth prior once) on three bench sequences,
# resumable in outputs/sweep_priors; then the photometric signal with ground-truth poses:
# reports/sweep_priors/ (about 45 min on 2 cores).
sweep-priors: $(STAMP)
	$(PY) -m harness synth --variant bench --out outputs/synthetic_bench --workers 2
	OMP_NUM_THREADS=1 $(PY) -m harness sweep-priors configs/experiments/sweep_priors.yaml --jobs 2 \
	    --out reports/sweep_priors
	OMP_NUM_THREADS=1 $(PY) -m romeo_harness.bench.gate_signal --jobs 2 --out reports/sweep_priors/gate_signal.md
	$(PY) -m harness report-index
	$(SITE)

clean-venv:
	rm -rf .venv
