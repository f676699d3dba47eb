"""Cost of the Rerun recording: a whole 8 h shift of face_40m, recorded vs not recorded.

Prints the median wall time of 3 runs each way, their ratio (target: recording adds
<= 30 %) and the .rrd file size. Uses physics fidelity when facesim.physics.executor
exists, else the fast fidelity, and says which.
"""

from __future__ import annotations

import importlib.util
import statistics
import tempfile
import time
from pathlib import Path

from facesim.api import simulate
from facesim.scenario import load_scenario
from facesim.viz import write_recording

SCENARIO = Path(__file__).resolve().parent.parent / "scenarios" / "face_40m.toml"
HOURS = 8.0
REPEATS = 3
TARGET_OVERHEAD = 0.30


def _fidelity() -> str:
    """physics when its executor is importable, else fast."""
    try:
        found = importlib.util.find_spec("facesim.physics.executor") is not None
    except ModuleNotFoundError:
        found = False
    return "physics" if found else "fast"


def _median_s(fidelity: str, rrd: Path | None) -> float:
    scenario = load_scenario(SCENARIO)
    times = []
    for _ in range(REPEATS):
        t0 = time.perf_counter()
        result = simulate(scenario, hours=HOURS, fidelity=fidelity, record_series=rrd is not None)
        if rrd is not None:
            write_recording(result, rrd)
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def main() -> None:
    """Print the table of plain vs recorded wall time, the overhead and the file size."""
    fidelity = _fidelity()
    with tempfile.TemporaryDirectory() as folder:
        rrd = Path(folder) / "shift.rrd"
        plain = _median_s(fidelity, None)
        recorded = _median_s(fidelity, rrd)
        size_mb = rrd.stat().st_size / 1e6
    overhead = recorded / plain - 1.0
    note = "" if fidelity == "physics" else " (facesim.physics.executor missing: fast fidelity)"
    print(f"face_40m, {HOURS:g} h shift, {fidelity} fidelity{note}, median of {REPEATS}")
    rows = [
        ("run, not recorded", f"{plain:.3f} s"),
        ("run + write_recording", f"{recorded:.3f} s"),
        ("ratio recorded / plain", f"{recorded / plain:.2f}"),
        ("recording overhead", f"{overhead:+.0%} (target <= {TARGET_OVERHEAD:.0%})"),
        (".rrd size", f"{size_mb:.2f} MB"),
    ]
    width = max(len(k) for k, _ in rows)
    for key, value in rows:
        print(f"{key:<{width}}  {value}")


if __name__ == "__main__":
    main()
