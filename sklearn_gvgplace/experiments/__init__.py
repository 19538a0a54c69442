"""The paper's experiment: leave-many-out runs, tables and figures."""

from ._protocol import default_baselines, run_paper_protocol
from ._report import format_tables, save_figures

__all__ = ["default_baselines", "format_tables", "run_paper_protocol", "save_figures"]
