"""The paper's tables: published numbers (configs/paper), builders from results, renderers.

``published`` reads and validates the transcribed tables; ``records`` turns a results
store (or the paper's per-sequence numbers) into per-sequence records and per-dataset
cells; ``model`` is the table every builder returns; ``layout``, ``vo_table`` and
``analysis_table`` build tables in the paper's layouts; ``render`` writes them as
Markdown, LaTeX and CSV; ``consistency`` checks the paper's numbers against each other;
``cli`` is the ``table`` command.
"""
