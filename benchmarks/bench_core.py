"""The core's speed against cb208a9 (before the redesign), side by side on this machine.

Run: ``python benchmarks/bench_core.py [--rounds N] [--quick]``. The benchmark checks out
cb208a9 into a temporary git worktree, then measures every workload in both trees, each
in its own subprocess with ``PYTHONPATH`` set to its tree, in interleaved rounds (base,
new, base, new, ...), so that a load change on a shared machine hits both alike. It
prints each target's median figures, their ratio and whether the target is met:

- fast fidelity, 8 h of face_30m and of face_40m, and 7 calendar days of face_30m:
  time per run, at least 4x faster;
- 1,000 replications of face_30m, 8 h, on the local pool: at least 4x faster;
- env steps per second, random masked, fast fidelity, face_15m and face_40m: at least
  2x faster;
- face_40m, 8 h, physics, as a process (``python -m facesim run``): at least 1.5x faster;
- memory of a fast run without history: the peak RSS of 30 calendar days over that of
  10 days, flat (at most 5 % or 5 MiB more).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
#: The scenario files every workload runs: this tree's, or their copies adapted for the
#: base (see adapt_scenarios), named by FACESIM_BENCH_SCENARIOS.
SCENARIOS = Path(os.environ.get("FACESIM_BENCH_SCENARIOS", ROOT / "scenarios"))
BASE_COMMIT = "cb208a9"
FACES = ("face_15m", "face_30m", "face_40m")


# -- the same scenario files on both sides ---------------------------------------------
def _without(text: str, removed: set[str]) -> str:
    """``text`` (a TOML file) without the keys and tables at the dotted paths ``removed``."""
    out: list[str] = []
    table = ""
    for line in text.splitlines():
        bare = line.strip()
        if bare.startswith("["):
            table = bare.strip("[]").strip()
        elif "=" in bare and not bare.startswith("#"):
            key = (
                f"{table}.{bare.split('=', 1)[0].strip()}" if table else bare.split("=")[0].strip()
            )
            if any(key == r or key.startswith(r + ".") for r in removed):
                continue
        if table and any(table == r or table.startswith(r + ".") for r in removed):
            continue
        out.append(line)
    return "\n".join(out) + "\n"


def adapt_scenarios(out_dir: Path) -> dict[str, list[str]]:
    """Copies of this tree's shipped faces that the tree on PYTHONPATH (the base) loads:
    each key or table it does not know is left out, and where the bolting table goes, a
    bolt's time is set so that a row of bolts takes as long as the bolting table makes it.
    Returns what was left out of each face."""
    import math
    import tomllib

    import facesim
    from facesim.errors import ScenarioError
    from facesim.scenario.loader import scenario_from_dict

    dropped: dict[str, list[str]] = {}
    out_dir.mkdir(parents=True, exist_ok=True)
    for face in FACES:
        text = (ROOT / "scenarios" / f"{face}.toml").read_text(encoding="utf-8")
        table = tomllib.loads(text)
        removed: set[str] = set()
        while True:
            try:
                scenario_from_dict(tomllib.loads(_without(text, removed)), face)
                break
            except ScenarioError as err:
                if "unknown key" not in str(err) or err.field in removed:
                    raise
                removed.add(err.field)
        adapted = _without(text, removed)
        platform = table.get("robots", {}).get("platform", {})
        if "robots.platform.bolting" in removed:
            b = platform["bolting"]
            per_bolt = 60.0 * b["bolt_length_m"] / b["drill_speed_m_per_min"]
            per_bolt += b["resin_s"] + b["insert_s"] + b["tension_s"]
            bolts = math.ceil(platform["bolts_per_row"] / platform["rigs"])
            row_s = bolts * per_bolt + b["mesh_per_row_s"] + b["rig_move_per_row_s"]
            adapted = adapted.replace(
                "[robots.platform]\n",
                f"[robots.platform]\ntime_per_bolt_s = {row_s / bolts!r}\n",
                1,
            )
            removed.add(f"robots.platform.time_per_bolt_s = {row_s / bolts:g} (added)")
        (out_dir / f"{face}.toml").write_text(adapted, encoding="utf-8")
        facesim.load_scenario(out_dir / f"{face}.toml")
        dropped[face] = sorted(removed)
    return dropped


# -- workloads (run inside a subprocess, against whichever tree is on PYTHONPATH) ------
def _per_run_s(name: str, runs: int, **when: float) -> float:
    import facesim

    scenario = facesim.load_scenario(SCENARIOS / f"{name}.toml")
    facesim.simulate(scenario, fidelity="fast", **when)  # warm the caches
    times = []
    for _ in range(runs):
        start = time.perf_counter()
        facesim.simulate(scenario, fidelity="fast", **when)
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def fast_30m_8h(quick: bool) -> float:
    """Median wall time in s of an 8 h fast run of face_30m."""
    return _per_run_s("face_30m", 5 if quick else 15, hours=8.0)


def fast_40m_8h(quick: bool) -> float:
    """Median wall time in s of an 8 h fast run of face_40m."""
    return _per_run_s("face_40m", 5 if quick else 15, hours=8.0)


def fast_30m_7d(quick: bool) -> float:
    """Median wall time in s of 7 calendar days of face_30m, fast."""
    return _per_run_s("face_30m", 2 if quick else 3, days=7.0)


def replications(quick: bool) -> float:
    """Wall time in s of 1,000 replications (200 with --quick) of face_30m, 8 h, fast,
    on the local pool."""
    import facesim
    from facesim.api import configure
    from facesim.replications import ReplicationOptions, replicate

    scenario = configure(facesim.load_scenario(SCENARIOS / "face_30m.toml"), 8.0, None, "fast")
    n = 200 if quick else 1_000
    start = time.perf_counter()
    summary = replicate(scenario, ReplicationOptions(replications=n, max_replications=n))
    assert summary["replications"] == n
    return time.perf_counter() - start


def _env_steps_per_s(name: str, seconds: float) -> float:
    import numpy as np

    import facesim.env as face_env

    env = face_env.parallel_env(scenario=SCENARIOS / f"{name}.toml", run__fidelity="fast")
    rng = np.random.default_rng(0)
    episodes = 0
    observations, _ = env.reset(seed=episodes)
    steps = 0
    start = time.perf_counter()
    while time.perf_counter() - start < seconds:
        agents = list(observations)
        masks = np.array([observations[a]["action_mask"] for a in agents])
        picks = np.argmax(masks * rng.random(masks.shape), axis=1)
        observations, *_ = env.step(dict(zip(agents, picks.tolist(), strict=True)))
        steps += 1
        if not env.agents:  # seeded episodes: both trees play the same ones
            episodes += 1
            observations, _ = env.reset(seed=episodes)
    return steps / (time.perf_counter() - start)


def env_15m(quick: bool) -> float:
    """Env steps per second, random masked, face_15m, fast."""
    return _env_steps_per_s("face_15m", 1.5 if quick else 3.0)


def env_40m(quick: bool) -> float:
    """Env steps per second, random masked, face_40m, fast."""
    return _env_steps_per_s("face_40m", 1.5 if quick else 3.0)


def physics_40m_8h(quick: bool) -> float:
    """Wall time in s of ``python -m facesim run face_40m --hours 8 --fidelity physics``
    (2 h with --quick), as a process."""
    hours = "2" if quick else "8"
    cmd = [sys.executable, "-m", "facesim", "run", str(SCENARIOS / "face_40m.toml")]
    cmd += ["--hours", hours, "--fidelity", "physics"]
    start = time.perf_counter()
    subprocess.run(cmd, check=True, capture_output=True)  # noqa: S603
    return time.perf_counter() - start


def _peak_rss_mib(days: float) -> float:
    import resource

    import facesim

    scenario = facesim.load_scenario(SCENARIOS / "face_30m.toml")
    facesim.simulate(scenario, days=days, fidelity="fast", keep_history=False)
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def rss_10d(quick: bool) -> float:
    """Peak RSS in MiB of a process that ran 10 calendar days of face_30m without history."""
    return _peak_rss_mib(5.0 if quick else 10.0)


def rss_30d(quick: bool) -> float:
    """Peak RSS in MiB of a process that ran 30 calendar days of face_30m without history."""
    return _peak_rss_mib(15.0 if quick else 30.0)


WORKLOADS: dict[str, Callable[[bool], float]] = {
    f.__name__: f
    for f in (
        fast_30m_8h,
        fast_40m_8h,
        fast_30m_7d,
        replications,
        env_15m,
        env_40m,
        physics_40m_8h,
        rss_10d,
        rss_30d,
    )
}


# -- the comparison --------------------------------------------------------------------
#: (label, workload, unit, higher is better, the ratio's target).
TARGETS = (
    ("face_30m 8 h fast, per run", "fast_30m_8h", "ms", False, 4.0),
    ("face_40m 8 h fast, per run", "fast_40m_8h", "ms", False, 4.0),
    ("face_30m 7 days fast, per run", "fast_30m_7d", "ms", False, 4.0),
    ("1,000 replications face_30m 8 h, local pool", "replications", "s", False, 4.0),
    ("env steps/s face_15m fast, random masked", "env_15m", "steps/s", True, 2.0),
    ("env steps/s face_40m fast, random masked", "env_40m", "steps/s", True, 2.0),
    ("face_40m 8 h physics, as a process", "physics_40m_8h", "s", False, 1.5),
)


def _run_here(tree: Path, scenarios: Path | None, *args: str) -> str:
    """This file run with ``args`` against ``tree`` (and its scenario files); its last
    line of output."""
    env = dict(os.environ, PYTHONPATH=str(tree))
    env.pop("FACESIM_DEBUG", None)
    env.pop("FACESIM_BENCH_SCENARIOS", None)
    if scenarios is not None:
        env["FACESIM_BENCH_SCENARIOS"] = str(scenarios)
    cmd = [sys.executable, str(Path(__file__).resolve()), *args]
    out = subprocess.run(cmd, env=env, cwd=tree, check=True, capture_output=True, text=True)  # noqa: S603
    return out.stdout.strip().splitlines()[-1]


def _measure(tree: Path, scenarios: Path | None, workload: str, quick: bool) -> float:
    args = ["--work", workload, *(["--quick"] if quick else [])]
    return float(json.loads(_run_here(tree, scenarios, *args))["value"])


def _base_worktree(tmp: Path) -> Path:
    tree = tmp / "base"
    subprocess.run(  # noqa: S603
        ["git", "-C", str(ROOT), "worktree", "add", "--detach", str(tree), BASE_COMMIT],  # noqa: S607
        check=True,
        capture_output=True,
    )
    return tree


def _report(figures: dict[str, dict[str, list[float]]], rounds: int, quick: bool) -> bool:
    scale = {"ms": 1e3, "s": 1.0, "steps/s": 1.0}
    size = " (quick)" if quick else ""
    print(f"{rounds} interleaved rounds, medians; base = {BASE_COMMIT}{size}")
    print(f"{'target':<46} {'base':>10} {'new':>10} {'ratio':>7} {'goal':>6}  verdict")
    every = True
    for label, workload, unit, higher, goal in TARGETS:
        base = statistics.median(figures[workload]["base"])
        new = statistics.median(figures[workload]["new"])
        ratio = new / base if higher else base / new
        met = ratio >= goal
        every &= met
        k = scale[unit]
        print(
            f"{label:<46} {base * k:>8.1f}{unit:>2} {new * k:>8.1f}{unit:>2} "
            f"{ratio:>6.2f}x {goal:>5.1f}x  {'met' if met else 'NOT met'}"
        )
    for tree in ("base", "new"):
        low = statistics.median(figures["rss_10d"][tree])
        high = statistics.median(figures["rss_30d"][tree])
        flat = high <= max(low * 1.05, low + 5.0)
        if tree == "new":
            every &= flat
        print(
            f"{'peak RSS 10 d -> 30 d without history, ' + tree:<46} {low:>8.1f}Mi "
            f"{high:>8.1f}Mi {high / low:>6.2f}x {'flat':>6}  {'met' if flat else 'NOT met'}"
        )
    print("every target met" if every else "some target NOT met")
    return every


def main() -> int:
    """Measure both trees in interleaved rounds and print the targets."""
    parser = argparse.ArgumentParser(description="the core's speed against cb208a9")
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--quick", action="store_true", help="smaller workloads")
    parser.add_argument("--work", choices=sorted(WORKLOADS), help=argparse.SUPPRESS)
    parser.add_argument("--only", default="", help="only workloads whose name contains this")
    parser.add_argument("--adapt", type=Path, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.work:
        print(json.dumps({"value": WORKLOADS[args.work](args.quick)}))
        return 0
    if args.adapt:
        print(json.dumps(adapt_scenarios(args.adapt)))
        return 0
    selected = [w for w in WORKLOADS if args.only in w]
    figures: dict[str, dict[str, list[float]]] = {w: {"base": [], "new": []} for w in WORKLOADS}
    with tempfile.TemporaryDirectory(prefix="facesim-bench-") as tmp:
        base = _base_worktree(Path(tmp))
        try:
            adapted = Path(tmp) / "scenarios"
            dropped = json.loads(_run_here(base, None, "--adapt", str(adapted)))
            for face, keys in dropped.items():
                print(f"{face} adapted for {BASE_COMMIT}: left out {', '.join(keys) or 'nothing'}")
            trees = (("base", base, adapted), ("new", ROOT, None))
            for r in range(args.rounds):
                for workload in selected:
                    for name, tree, scenarios in trees:
                        value = _measure(tree, scenarios, workload, args.quick)
                        figures[workload][name].append(value)
                print(f"round {r + 1} of {args.rounds} done", file=sys.stderr, flush=True)
        finally:
            subprocess.run(  # noqa: S603
                ["git", "-C", str(ROOT), "worktree", "remove", "--force", str(base)],  # noqa: S607
                check=False,
                capture_output=True,
            )
    if args.only:
        for workload in selected:
            print(workload, {k: statistics.median(v) for k, v in figures[workload].items()})
        return 0
    _report(figures, args.rounds, args.quick)
    return 0


if __name__ == "__main__":
    sys.exit(main())
