"""The `facesim` command: it parses arguments and calls the Python API (``facesim.api``)."""

from __future__ import annotations

import argparse
import json
import os
import sys
import warnings
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from facesim.decisions.cli import (
    add_compare_arguments,
    add_set_argument,
    add_study_commands,
    add_uncertain_argument,
)
from facesim.errors import EXIT_FACE_HELD, FaceHeldError, UserInputError, needs_extra
from facesim.io import output_file, output_folder

if TYPE_CHECKING:
    from facesim.scenario.schema import Scenario

STRATEGIES = ("paper", "pipelined", "bidirectional")
EXIT_USER_ERROR = 2
EXIT_BROKEN_PIPE = 128 + 13  # as a shell reports a process ended by SIGPIPE
DEFAULT_REPLICATIONS = 10  # the start of a --ci run without --replications


class _Parser(argparse.ArgumentParser):
    """argparse with a one-line error and exit code 2."""

    def error(self, message: str) -> None:  # type: ignore[override]
        raise UserInputError(self.prog, message)


def default_scenario(name: str) -> Path:
    """A shipped scenario file by name, e.g. ``paper_tsr``."""
    from facesim.scenario.shipped import resolve

    return resolve(name)


def _cmd_validate(args: argparse.Namespace) -> int:
    from facesim.validate import all_ok, format_table, validation_rows

    rows = validation_rows(args.scenario, physics=args.physics)
    if args.json:
        print(json.dumps([r.as_json() for r in rows], indent=1))
    else:
        print(format_table(rows))
    return 0 if all_ok(rows) else 1


def _cmd_check(args: argparse.Namespace) -> int:
    from facesim.scenario.check import run_check

    return run_check(args)


def _scenario_path(text: str) -> Path:
    """An argparse type: a scenario file, or the name of a shipped one (``face_30m``)."""
    from facesim.scenario.shipped import resolve

    try:
        return resolve(text)
    except UserInputError as err:
        raise argparse.ArgumentTypeError(f"{err.expected}, got {text!r}") from None


def _cmd_scenarios(args: argparse.Namespace) -> int:
    from facesim.scenario import shipped

    if args.action == "copy":
        target = shipped.copy_shipped(args.name, args.dir, args.as_name)
        print(
            f"{args.name} copied to {target} as {target.stem}; "
            f"edit it and run: facesim check {target}"
        )
        return 0
    names = shipped.shipped_names()
    width = max(len(n) for n in names)
    for name in names:
        print(f"{name:<{width}}  {shipped.summary(name)}")
    return 0


def _cmd_run(args: argparse.Namespace) -> int:
    from facesim.api import configure, simulate
    from facesim.decisions.overrides import apply_set, parse_set, shown
    from facesim.kpi.table import format_kpis
    from facesim.scenario import load_scenario

    sets = parse_set(args.set)
    scenario = configure(
        apply_set(load_scenario(args.scenario), sets),
        args.hours,
        args.seed,
        args.fidelity,
        args.days,
    )
    if args.strategy is not None:
        scenario = scenario.with_overrides({"strategy.name": args.strategy})
    if args.uncertain:
        from facesim.decisions.uncertain import run_uncertain

        return run_uncertain(scenario, sets, args)
    if args.spawn:
        from facesim.viz import require_display

        if args.rrd is None:
            raise UserInputError("--spawn", "only with --rrd PATH, the recording to open")
        require_display("--spawn", args.rrd)
    if args.panel:
        from facesim.panel.cli import run_panel_command

        return run_panel_command(scenario, args)
    if args.until_m is not None:
        raise UserInputError("--until-m", "only with --panel, the advance a panel run stops at")
    if args.replications is not None or args.ci is not None:
        return _run_replications(scenario, args, sets)
    with _Progress(scenario.run.hours) as progress:
        result = simulate(scenario, progress=progress, record_series=args.rrd is not None)
    print(format_kpis(result.kpis))
    if sets:
        print(f"overrides: {shown(sets)}")
    if args.json is not None:
        from facesim.io import atomic_write_json

        atomic_write_json(args.json, {**result.kpis, "overrides": sets})
        print(f"KPIs written to {args.json}")
    if args.rrd is not None:
        from facesim.viz import write_recording

        write_recording(result, args.rrd, spawn=args.spawn, overrides=sets)
        print(f"Rerun recording written to {args.rrd} (open it with: facesim view {args.rrd})")
    if result.kpis["advance_m"] <= 0.0:
        from facesim.kpi.held import no_advance_line

        raise FaceHeldError(no_advance_line(result.scenario, result.events, result.records))
    return 0


def _run_replications(scenario: Scenario, args: argparse.Namespace, sets: dict) -> int:
    from facesim.replications import ReplicationOptions, format_summary, replicate

    if args.rrd is not None:
        raise UserInputError("--rrd", "records one run; leave out --replications to record")
    # --ci alone starts from 10 seeds; an explicit count below 2 is refused, 0 included.
    replications = DEFAULT_REPLICATIONS if args.replications is None else args.replications
    options = ReplicationOptions(
        replications=replications,
        ci=args.ci,
        max_replications=args.max_replications
        if args.max_replications is not None
        else max(200, replications),
        workers=args.workers,
    )
    summary = {**replicate(scenario, options), "overrides": sets}
    print(format_summary(summary))
    if args.json is not None:
        from facesim.io import atomic_write_json

        atomic_write_json(args.json, summary)
        print(f"replications written to {args.json}")
    return 0


def _cmd_report(args: argparse.Namespace) -> int:
    from facesim.decisions.overrides import apply_set, parse_set
    from facesim.report import build_report, write_report
    from facesim.scenario import load_scenario

    if args.replications is not None and args.replications < 2:
        raise UserInputError(
            "--replications",
            f"a whole number >= 2 (leave it out for one run), got {args.replications}",
        )
    sets = parse_set(args.set)
    scenario = apply_set(load_scenario(args.scenario), sets)
    page = build_report(scenario, args.days, args.fidelity, args.replications or 0, overrides=sets)
    print(f"report written to {write_report(args.out, page)}")
    return 0


def _cmd_compare(args: argparse.Namespace) -> int:
    from facesim.decisions.compare import run_compare

    return run_compare(args)


def _cmd_explain(args: argparse.Namespace) -> int:
    from facesim.kpi import registry

    if args.markdown:
        from facesim.kpi.glossary import glossary_markdown

        print(glossary_markdown())
        return 0
    if not args.name:
        for kind in ("kpi", "gate", "term"):
            print(f"{kind}s: {', '.join(registry.names(kind))}")
        return 0
    from facesim.kpi.explain import describe

    print(describe(" ".join(args.name)))
    return 0


def _cmd_view(args: argparse.Namespace) -> int:
    from facesim.viz import view_recording

    if not args.path.is_file():
        raise UserInputError("PATH", f"an existing .rrd file, got {str(args.path)!r}")
    return view_recording(args.path, connect=args.connect)


def _cmd_sweep(args: argparse.Namespace) -> int:
    from facesim.decisions.overrides import set_axes
    from facesim.scenario import load_scenario

    with needs_extra("sweep", "sweep"):
        from facesim.sweep import parse_vary, run_sweep

        summary = run_sweep(
            load_scenario(args.scenario),
            [*set_axes(args.set), *(parse_vary(text) for text in args.vary)],
            args.seeds,
            args.out,
            hours=args.hours,
            fidelity=args.fidelity,
            engine=args.engine,
            scheduler=args.scheduler,
            workers=args.workers,
            progress=sys.stderr.isatty(),
        )
    print(f"{summary.total} runs in {summary.out}: {summary.ran} run, {summary.skipped} resumed")
    return 0


def _cmd_plot(args: argparse.Namespace) -> int:
    with needs_extra("plot", "sweep"):
        from facesim.sweep import plot_results

        out = plot_results(args.results, args.x, args.y, args.out, hue=args.hue, band=args.band)
    print(f"plot written to {out}")
    return 0


class _Progress:
    """A tqdm bar over simulated hours, shown on long runs when stderr is a terminal."""

    def __init__(self, hours: float) -> None:
        self.hours = hours
        self.bar = None

    def __enter__(self) -> Callable[[float], None] | None:
        if self.hours < 2 or not sys.stderr.isatty():
            return None
        from tqdm import tqdm

        self.bar = tqdm(total=round(self.hours * 3600), unit="sim s", file=sys.stderr)

        def update(t_s: float) -> None:
            self.bar.n = min(round(t_s), self.bar.total)
            self.bar.refresh()

        return update

    def __exit__(self, *exc: object) -> None:
        if self.bar is not None:
            self.bar.close()


def _positive_float(text: str) -> float:
    """An argparse type: a finite number > 0."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not 0 < value < float("inf"):
        raise argparse.ArgumentTypeError(f"expected a finite number > 0, got {text!r}")
    return value


def _whole(text: str) -> int:
    """An argparse type: a whole number >= 0."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number >= 0, got {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"expected a whole number >= 0, got {text!r}")
    return value


DESCRIPTION = """\
Simulate a short-wall coal face worked by robots (cutter, conveyor, temporary support
robots, bolting platforms) and measure how fast it advances safely.

first steps:
  facesim scenarios                        the shipped scenarios (face_15m ... face_40m)
  facesim check face_30m                   a planner's pre-flight check of one
  facesim run face_30m --fidelity fast     one 8 h shift and its KPIs
  facesim explain advance_m_per_day        what a KPI, gate or term means
"""

_SCENARIO_DEFAULT = "default: the scenario's run.{}, {} in the shipped files"

RUN_FIDELITY = (
    "Fidelity: by default the scenario's run.fidelity, physics in the shipped files: one "
    "shift with every move stepped in pymunk and its forces measured, as a reviewer "
    "watches it. compare, report and sweep default to fast, because they run many shifts."
)
MANY_RUNS_FIDELITY = (
    "Fidelity: fast by default, the same strategies, gates and KPIs in closed form, "
    "because this runs many shifts or days (an 8 h shift of face_30m: 0.1 s of CPU "
    "against 9 s in physics); --fidelity physics steps every move in pymunk."
)


def _add_seed(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--seed",
        type=_whole,
        default=None,
        help=f"the random seed ({_SCENARIO_DEFAULT.format('seed', 0)})",
    )


def _add_fidelity(p: argparse.ArgumentParser, default: str | None) -> None:
    shown = (
        _SCENARIO_DEFAULT.format("fidelity", "physics") if default is None else f"default {default}"
    )
    p.add_argument(
        "--fidelity",
        choices=("physics", "fast"),
        default=default,
        help=f"physics (pymunk-stepped moves) or fast (closed form; {shown})",
    )


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of every subcommand."""
    parser = _Parser(
        prog="facesim",
        description=DESCRIPTION,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    p = sub.add_parser("validate", help="the model (and physics) against the paper's numbers")
    p.add_argument(
        "scenario",
        nargs="?",
        type=_scenario_path,
        default=None,
        help="a TSR scenario file or shipped name (default: paper_tsr)",
    )
    p.add_argument("--physics", action="store_true", help="add the pymunk physics values")
    p.add_argument("--json", action="store_true", help="print JSON instead of a table")
    p.set_defaults(func=_cmd_validate)

    p = sub.add_parser("check", help="a planner's pre-flight check of a scenario")
    p.add_argument("scenario", type=_scenario_path, help="a scenario file")
    p.add_argument("--json", action="store_true", help="print JSON instead of a table")
    p.add_argument("--strategy", choices=STRATEGIES, default=None)
    add_set_argument(p)
    p.set_defaults(func=_cmd_check)

    p = sub.add_parser("run", help="run a shift and print its KPIs", description=RUN_FIDELITY)
    p.add_argument("scenario", type=_scenario_path, help="a scenario file or shipped name")
    when = p.add_mutually_exclusive_group()
    when.add_argument(
        "--hours",
        type=_positive_float,
        default=None,
        help=f"hours of continuous production ({_SCENARIO_DEFAULT.format('hours', 8)})",
    )
    when.add_argument(
        "--days", type=_positive_float, default=None, help="calendar days through the roster"
    )
    _add_seed(p)
    _add_fidelity(p, None)
    p.add_argument("--strategy", choices=STRATEGIES, default=None)
    p.add_argument("--json", type=output_file, default=None, help="write the KPIs as JSON here")
    p.add_argument("--rrd", type=output_file, default=None, help="write a Rerun recording here")
    p.add_argument(
        "--spawn", action="store_true", help="open the recording in a new Rerun viewer too"
    )
    p.add_argument(
        "--replications",
        type=_whole,
        default=None,
        help="run N >= 2 spawned seeds, with 95%% CIs (default: one run; --ci alone: 10)",
    )
    p.add_argument(
        "--ci",
        type=_positive_float,
        default=None,
        help="add replications until each headline KPI's relative 95%% half-width <= this",
    )
    p.add_argument("--max-replications", type=_whole, default=None, help="the cap of --ci")
    p.add_argument("--workers", type=_whole, default=None, help="pool processes (default: CPUs)")
    p.add_argument(
        "--panel",
        action="store_true",
        help="calendar days through the roster until the scenario's [panel] is mined",
    )
    p.add_argument(
        "--until-m", type=_positive_float, default=None, help="with --panel: stop at this advance"
    )
    add_set_argument(p)
    add_uncertain_argument(p)
    p.set_defaults(func=_cmd_run)

    p = sub.add_parser(
        "report",
        help="a self-contained HTML shift report of a scenario",
        description=MANY_RUNS_FIDELITY,
    )
    p.add_argument("scenario", type=_scenario_path, help="a scenario file or shipped name")
    p.add_argument("--days", type=_positive_float, default=1.0, help="calendar days (default 1)")
    _add_fidelity(p, "fast")
    p.add_argument(
        "--replications",
        type=_whole,
        default=None,
        help="seeds for the CIs, at least 2 (default: one run)",
    )
    p.add_argument("--out", type=output_file, required=True, help="the HTML file to write")
    add_set_argument(p)
    p.set_defaults(func=_cmd_report)

    p = sub.add_parser(
        "compare",
        help="a table of KPIs, scenarios x strategies (md, csv or json)",
        description=MANY_RUNS_FIDELITY,
    )
    p.add_argument("scenarios", nargs="+", type=_scenario_path, help="scenario files or names")
    p.add_argument("--strategies", default=",".join(STRATEGIES), help="comma-separated names")
    when = p.add_mutually_exclusive_group()
    when.add_argument(
        "--hours", type=_positive_float, default=None, help="hours per run (default 8)"
    )
    when.add_argument(
        "--days", type=_positive_float, default=None, help="calendar days through the roster"
    )
    _add_seed(p)
    _add_fidelity(p, "fast")
    add_set_argument(p)
    add_compare_arguments(p)
    p.add_argument(
        "--no-delays",
        action="store_true",
        help="turn the scenarios' random delays off, to compare the strategies alone",
    )
    p.add_argument(
        "--format",
        choices=("md", "csv", "json"),
        default="md",
        help="md: a Markdown table (default); csv: headline KPIs in SI units; json: every KPI",
    )
    p.set_defaults(func=_cmd_compare)

    p = sub.add_parser("explain", help="what a KPI, gate or term means, with its unit")
    p.add_argument(
        "name",
        nargs="*",
        default=None,
        help="e.g. advance_m_per_day, sbend_articulation, 'friction margin' (none: list all)",
    )
    p.add_argument(
        "--markdown", action="store_true", help="print every gate and term as a Markdown table"
    )
    p.set_defaults(func=_cmd_explain)

    p = sub.add_parser("scenarios", help="list the shipped scenarios, or copy one to start from")
    actions = p.add_subparsers(dest="action", parser_class=_Parser)
    actions.add_parser("list", help="list the shipped scenarios (the default)")
    q = actions.add_parser(
        "copy", help="copy a shipped scenario into a folder as NEW.toml, named NEW inside"
    )
    q.add_argument("name", metavar="NAME", help="a shipped name, e.g. face_30m")
    q.add_argument("dir", metavar="DIR", type=output_folder, help="the folder to copy it into")
    q.add_argument(
        "--as",
        dest="as_name",
        metavar="NEW",
        default=None,
        help="the new scenario's name and file stem (default: NAME)",
    )
    p.set_defaults(func=_cmd_scenarios)

    p = sub.add_parser(
        "view", help="open a Rerun recording in a new viewer (its server on 127.0.0.1)"
    )
    p.add_argument("path", type=Path, help="a .rrd file")
    p.add_argument(
        "--connect",
        metavar="URL",
        default=None,
        help="send it to a running viewer instead, e.g. rerun+http://127.0.0.1:9876/proxy",
    )
    p.set_defaults(func=_cmd_view)

    p = sub.add_parser(
        "sweep",
        help="run a scenario over varied fields and seeds into Parquet",
        description=MANY_RUNS_FIDELITY,
    )
    p.add_argument("scenario", type=_scenario_path, help="a scenario file or shipped name")
    p.add_argument(
        "--vary",
        action="append",
        default=[],
        metavar="PATH=SPEC",
        help="a field by dotted path and a range start:stop:step (stop included) or a list a,b,c",
    )
    p.add_argument("--seeds", type=_whole, default=1, help="run seeds 0..N-1 (default 1)")
    p.add_argument("--out", type=output_folder, required=True, help="the results dataset directory")
    p.add_argument("--engine", choices=("local", "dask"), default="local")
    p.add_argument("--scheduler", default=None, help="a Dask scheduler address (engine dask)")
    p.add_argument("--workers", type=_whole, default=None, help="worker processes (default: CPUs)")
    p.add_argument(
        "--hours",
        type=_positive_float,
        default=None,
        help=f"hours per run ({_SCENARIO_DEFAULT.format('hours', 8)})",
    )
    _add_fidelity(p, "fast")
    add_set_argument(p)
    p.set_defaults(func=_cmd_sweep)

    p = sub.add_parser("plot", help="plot a sweep's KPI against a varied field: mean and spread")
    p.add_argument("results", type=Path, help="a sweep's results directory")
    p.add_argument("--x", required=True, help="the column on the x axis, e.g. face.length_m")
    p.add_argument(
        "--y", required=True, help="the KPI on the y axis, e.g. advance_m_per_continuous_8h"
    )
    p.add_argument("--hue", default=None, help="a column to draw one line per value of")
    p.add_argument(
        "--band",
        choices=("ci95", "minmax", "std"),
        default="ci95",
        help="the band: 95%% CI of the mean (default), min-max or ±1 std over seeds",
    )
    p.add_argument("--out", type=output_file, required=True, help="the PNG to write")
    p.set_defaults(func=_cmd_plot)
    add_study_commands(sub)

    from facesim.bound.cli import add_parser as add_bound_parser

    add_bound_parser(sub)
    return parser


def _one_line_warning(
    message: Warning | str, category: type[Warning], *_: object, **__: object
) -> None:
    """Show a warning (e.g. a face length outside 15–40 m) as one line on stderr."""
    print(f"facesim: warning: {message}", file=sys.stderr)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point: returns the exit code (0 ok, 1 failed check, 2 bad input, 3 a face
    that never advanced)."""
    warnings.showwarning = _one_line_warning
    try:
        args = build_parser().parse_args(argv)
        code = int(args.func(args))
        sys.stdout.flush()  # so that a closed pipe shows here, not at exit
        return code
    except BrokenPipeError:
        # The reader (e.g. `| head`) stopped reading: end quietly, as Unix tools do.
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
        return EXIT_BROKEN_PIPE
    except UserInputError as err:
        print(f"facesim: error: {err}", file=sys.stderr)
        return EXIT_USER_ERROR
    except FaceHeldError as held:
        print(f"facesim: face held: {held}", file=sys.stderr)
        return EXIT_FACE_HELD
    except KeyboardInterrupt:
        print("facesim: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
