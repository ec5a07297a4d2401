"""The paper's tables: published numbers (configs/paper), builders from results, renderers.

``published`` reads and validates the transcribed tables (``paper_model``: what such a
table is; ``paper_yaml``: YAML whose errors name file, line and key); ``paper_records``
gives the published numbers as a frame and as per-sequence records; ``records`` turns a
results store into per-sequence records and per-dataset cells; ``model`` is the table
every builder returns; ``layout``, ``vo_table`` and ``analysis_table`` build tables in
the paper's layouts (``extra_datasets``: columns for datasets the paper does not
evaluate); ``render`` writes them as Markdown, LaTeX and CSV; ``consistency`` checks the
paper's numbers against each other. The ``table`` command is ``harness.cli.table``.
"""
