"""Report figures (matplotlib, Agg): trajectories top-down, residual flow, error along path.

``write_sequence_figures`` draws one sequence across methods from a results store;
``write_store_figures`` every sequence of a store. The plotting functions take
trajectories and arrays and return Figures, for notebooks and other reports.
"""

from romeo_harness.report.figures.plots import (
    FigureError,
    plot_error_along_trajectory,
    plot_residual_flow,
    plot_trajectories_top_down,
)
from romeo_harness.report.figures.sequence import (
    SequenceFigures,
    save_figure,
    write_sequence_figures,
    write_store_figures,
)

__all__ = [
    "FigureError",
    "SequenceFigures",
    "plot_error_along_trajectory",
    "plot_residual_flow",
    "plot_trajectories_top_down",
    "save_figure",
    "write_sequence_figures",
    "write_store_figures",
]
