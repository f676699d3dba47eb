"""The decision commands' arguments (``--set``, ``--uncertain``, compare's replications)
and the ``sensitivity`` and ``optimise`` subcommands. Imports stay inside the functions,
so ``facesim --help`` stays quick."""

from __future__ import annotations

import argparse
from pathlib import Path

from facesim.decisions.compare import add_compare_arguments, add_engine_arguments
from facesim.decisions.overrides import add_set_argument
from facesim.io import output_file

__all__ = [
    "add_compare_arguments",
    "add_set_argument",
    "add_study_commands",
    "add_uncertain_argument",
]


def add_uncertain_argument(parser: argparse.ArgumentParser) -> None:
    """``run --uncertain``."""
    parser.add_argument(
        "--uncertain",
        action="store_true",
        help="with --replications N: each replication also draws the scenario's "
        "[uncertainty] parameters from its seed",
    )


def _study_base(args: argparse.Namespace):  # noqa: ANN202 - a Scenario, imported lazily
    from facesim.api import configure
    from facesim.decisions.overrides import apply_set, parse_set
    from facesim.scenario import load_scenario

    sets = parse_set(args.set)
    hours = args.hours if args.hours is not None or args.days is not None else None
    days = args.days if args.days is not None or hours is not None else 1.0
    scenario = configure(
        apply_set(load_scenario(args.scenario), sets), hours, args.seed, args.fidelity, days
    )
    return scenario, sets


def _cmd_sensitivity(args: argparse.Namespace) -> int:
    from facesim.decisions.engine import StudyRunner, check_kpi
    from facesim.decisions.sensitivity import Study, format_ranking, run_study
    from facesim.errors import needs_extra

    kpi = check_kpi(args.kpi, "--kpi")
    scenario, sets = _study_base(args)
    study = Study(scenario, kpi, args.method, args.samples, args.replications)
    study.check()
    with needs_extra("sensitivity", "decisions"):
        import SALib  # noqa: F401 - the extra's check, before anything runs
    with StudyRunner([scenario], args.engine, args.scheduler, args.workers, True) as runner:
        result = run_study(study, runner)
    result["overrides"] = sets
    print(format_ranking(result))
    if args.json is not None:
        from facesim.io import atomic_write_json

        atomic_write_json(args.json, result)
        print(f"study written to {args.json}")
    if args.plot is not None:
        with needs_extra("sensitivity --plot", "sweep"):
            from facesim.decisions.plots import plot_study

            print(f"plot written to {plot_study(result, args.plot)}")
    return 0


def _cmd_optimise(args: argparse.Namespace) -> int:
    from facesim.decisions.engine import StudyRunner, check_kpi
    from facesim.decisions.optimise import (
        Objective,
        format_optimum,
        optimise,
        parse_constraint,
        parse_dimension,
    )
    from facesim.errors import UserInputError, needs_extra

    kpi = check_kpi(args.objective, "--objective")
    constraints = tuple(parse_constraint(text) for text in args.constraint)
    scenario, sets = _study_base(args)
    if not args.vary:
        raise UserInputError("--vary", "expected at least one KEY=SPEC to optimise over")
    dims = [parse_dimension(text, scenario) for text in args.vary]
    objective = Objective(kpi, not args.minimise, constraints, args.replications, args.trials)
    with needs_extra("optimise", "decisions"):
        import optuna  # noqa: F401 - the extra's check, before anything runs
    storage = None if args.storage is None else str(args.storage)
    with StudyRunner([scenario], args.engine, args.scheduler, args.workers) as runner:
        result = optimise(scenario, dims, objective, runner, storage)
    result["overrides"] = sets
    print(format_optimum(result))
    if args.json is not None:
        from facesim.io import atomic_write_json

        atomic_write_json(args.json, result)
        print(f"study written to {args.json}")
    if args.out is not None:
        from facesim.decisions.toml_out import scenario_toml
        from facesim.io import atomic_write_bytes

        best = scenario.with_overrides(result["best"]["params"])
        header = (
            f"{best.name}: the best configuration facesim optimise found for "
            f"{result['direction']} {kpi}\nover {result['trials']} trials of "
            f"{result['replications']} seeds: {result['best']['params']}"
        )
        atomic_write_bytes(args.out, scenario_toml(best, header).encode())
        print(f"best configuration written to {args.out} (check it: facesim check {args.out})")
    return 0


def _scenario_path(text: str) -> Path:
    """An argparse type: a scenario file, or the name of a shipped one."""
    from facesim.errors import UserInputError
    from facesim.scenario.shipped import resolve

    try:
        return resolve(text)
    except UserInputError as err:
        raise argparse.ArgumentTypeError(f"{err.expected}, got {text!r}") from None


def _positive(text: str) -> float:
    """An argparse type: a finite number > 0."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not 0 < value < float("inf"):
        raise argparse.ArgumentTypeError(f"expected a finite number > 0, got {text!r}")
    return value


def _add_study_run(p: argparse.ArgumentParser) -> None:
    p.add_argument("scenario", type=_scenario_path, help="a scenario file or shipped name")
    when = p.add_mutually_exclusive_group()
    when.add_argument(
        "--days", type=_positive, default=None, help="calendar days per run (default 1)"
    )
    when.add_argument("--hours", type=_positive, default=None, help="hours per run instead")
    p.add_argument("--seed", type=int, default=None, help="the study's seed (default run.seed)")
    p.add_argument(
        "--fidelity",
        choices=("physics", "fast"),
        default="fast",
        help="physics (pymunk-stepped moves) or fast (closed form; default fast)",
    )
    add_set_argument(p)
    add_engine_arguments(p)
    p.add_argument("--json", type=output_file, default=None, help="write the study as JSON here")


def add_study_commands(sub: argparse._SubParsersAction) -> None:
    """Register ``sensitivity`` and ``optimise``."""
    p = sub.add_parser(
        "sensitivity", help="which [uncertainty] ranges drive a KPI (oat, morris or sobol)"
    )
    _add_study_run(p)
    p.add_argument("--kpi", required=True, help="the KPI studied, e.g. advance_m_per_day")
    p.add_argument("--method", choices=("oat", "morris", "sobol"), default="morris")
    p.add_argument(
        "--samples",
        type=int,
        default=None,
        help="morris: trajectories r (default 10, >= 2); sobol: N, a power of 2 (default 64)",
    )
    p.add_argument(
        "--replications", type=int, default=1, help="common seeds averaged per point (default 1)"
    )
    p.add_argument(
        "--plot", type=output_file, default=None, help="write the ranked indices as a PNG"
    )
    p.set_defaults(func=_cmd_sensitivity)

    p = sub.add_parser(
        "optimise", aliases=["optimize"], help="the best values of a few fields, by Optuna"
    )
    _add_study_run(p)
    p.add_argument(
        "--vary",
        action="append",
        default=[],
        metavar="KEY=SPEC",
        help="a field and its range: low:high (integers or numbers) or a,b,c (categories)",
    )
    p.add_argument("--objective", required=True, help="the KPI to optimise")
    way = p.add_mutually_exclusive_group()
    way.add_argument("--maximise", action="store_true", help="the default")
    way.add_argument("--minimise", action="store_true")
    p.add_argument(
        "--constraint",
        action="append",
        default=[],
        metavar="KPI<=VALUE",
        help="a bound on a KPI's mean over the seeds (repeatable; <= or >=)",
    )
    p.add_argument("--trials", type=int, default=30, help="trials in all (default 30)")
    p.add_argument("--replications", type=int, default=4, help="seeds per trial (default 4)")
    p.add_argument(
        "--out", type=output_file, default=None, help="write the best as a scenario file"
    )
    p.add_argument(
        "--storage",
        type=output_file,
        default=None,
        help="an SQLite file the study lives in and resumes from",
    )
    p.set_defaults(func=_cmd_optimise)
