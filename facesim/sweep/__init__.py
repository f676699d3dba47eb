"""facesim.sweep: parameter sweeps on a local process pool or on Dask, and their plots.

Results go to a Parquet dataset directory with one row per run: a column per varied
field named by its dotted path (``face.length_m``), ``seed``, then every KPI under its
JSON name; nested KPIs (``utilisation``, ``waiting_s``, ``bottleneck``,
``gate_refusals``, ``tasks_done``) are key-sorted JSON strings.
"""

from facesim.sweep.plot import band_series, plot_results
from facesim.sweep.runner import SweepSummary, run_sweep
from facesim.sweep.spec import Axis, Case, expand_cases, parse_vary
from facesim.sweep.store import ResultStore, read_results

__all__ = [
    "Axis",
    "Case",
    "ResultStore",
    "SweepSummary",
    "band_series",
    "expand_cases",
    "parse_vary",
    "plot_results",
    "read_results",
    "run_sweep",
]
