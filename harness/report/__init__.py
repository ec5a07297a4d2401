"""The report layer: tables, figures and exports, made from run records and configs."""
