"""The evaluation core: trajectories, formats, association, alignment, metrics. numpy/scipy only."""
