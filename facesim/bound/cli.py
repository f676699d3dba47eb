"""The ``facesim bound`` command: its arguments and what it runs."""

from __future__ import annotations

import argparse
from pathlib import Path

from facesim.errors import UserInputError, needs_extra
from facesim.io import output_file


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Register ``facesim bound`` on the CLI's subparsers."""
    p = sub.add_parser(
        "bound",
        help="an upper bound on a deterministic shift's advance (OR-Tools CP-SAT)",
        description="Fidelity: fast, delays off, always: the bound and its replayed "
        "schedule are a deterministic shift in closed form.",
    )
    p.add_argument(
        "scenario", type=_scenario_path, help="a scenario file or a shipped scenario's name"
    )
    p.add_argument("--hours", type=float, default=None, help="horizon, h (default: run.hours)")
    p.add_argument("--time-limit", type=float, default=60.0, help="solver time, s (default 60)")
    p.add_argument("--workers", type=int, default=1, help="solver threads (default 1)")
    p.add_argument(
        "--json", type=output_file, default=None, help="write the result as JSON to this path"
    )
    p.set_defaults(func=run)


def _scenario_path(text: str) -> Path:
    from facesim.scenario.shipped import resolve

    try:
        return resolve(text)
    except UserInputError as err:
        raise argparse.ArgumentTypeError(f"{err.expected}, got {text!r}") from None


def run(args: argparse.Namespace) -> int:
    """Solve, print, and write the JSON."""
    from facesim.bound import bound_scenario, format_bound
    from facesim.scenario import load_scenario

    scenario = load_scenario(args.scenario)
    hours = scenario.run.hours if args.hours is None else args.hours
    if not 0 < hours <= 24:
        raise UserInputError("--hours", f"a horizon in (0, 24] h, got {hours!r}")
    if not args.time_limit > 0:
        raise UserInputError("--time-limit", f"seconds > 0, got {args.time_limit!r}")
    if args.workers < 1:
        raise UserInputError("--workers", f"a whole number >= 1, got {args.workers!r}")
    with needs_extra("bound", "bound"):
        result = bound_scenario(scenario, hours, args.time_limit, args.workers)
    print(format_bound(result))
    if args.json is not None:
        from facesim.io import atomic_write_json

        atomic_write_json(args.json, result.as_json())
        print(f"bound written to {args.json}")
    return 0
