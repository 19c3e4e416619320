"""``biped study NAME``: the paper's parameter studies, stability and energy analyses."""

from __future__ import annotations

import argparse
from pathlib import Path

from hzdwalk.biped.run_options import add_model_options, add_run_options, config_from_args
from hzdwalk.hzd import write_json_atomic
from hzdwalk.optim.run_lock import run_lock
from hzdwalk.optim.studies import STUDIES, Study, get_study, tiny
from hzdwalk.optim.study_runs import run_energy, run_stability, run_sweep


def run_study(args: argparse.Namespace) -> int:
    """Run one study (or analysis) and write its table and figure.

    Returns 1 when a speed has no verified gait or a stability point is not confirmed by
    its full-order simulations (inside the basin converging, outside falling).
    """
    study = get_study(args.name)
    base = config_from_args(args)
    if args.tiny:
        base = tiny(base)
    folder = Path(base.out or f"out/study/{args.name}")
    with run_lock(folder):
        if isinstance(study, Study):
            report = run_sweep(study, base, folder, args.no_verify)
        elif study == "stability":
            report = run_stability(base, folder, args.no_verify)
        else:
            report = run_energy(base, folder, args.no_verify)
    write_json_atomic(folder / f"{args.name}.json", report)
    from hzdwalk.viz.study_figures import study_figures

    figures = study_figures(report, folder)
    confirmed = True  # the stability analysis sets it from its full-order checks
    if "table" in report:
        (folder / f"{args.name}.md").write_text(report["table"] + "\n")
        print(report["table"])
    elif args.name == "stability":
        ok = sum(r["inside_converges"] and r["outside_fails"] for r in report["rows"])
        print(f"stability: {ok}/{len(report['rows'])} points confirmed by full-order simulation")
        confirmed = ok == len(report["rows"]) > 0
    else:
        print(
            f"energy: double-step frequency within 1.5 % of the swing-leg eigenfrequency at "
            f"{report['resonance_within_1.5_percent']} (0.6-2.0 m/s, with spring)"
        )
    print(
        f"wrote {folder / (args.name + '.json')} and {len(figures)} figures "
        f"in {report['wall_time']:.0f} s"
    )
    return 0 if confirmed and report.get("all_solved", True) else 1


def add_commands(subparsers: argparse._SubParsersAction) -> None:
    """Register ``study``."""
    parser = subparsers.add_parser("study", help="a parameter study of the paper (Sec. 4, App. A)")
    parser.add_argument("name", help=f"one of {', '.join([*STUDIES, 'stability', 'energy'])}")
    parser.add_argument("--out", help="output folder (default out/study/NAME)")
    add_model_options(parser)  # --config, --robot, --mu0, ... as for springs
    parser.add_argument(
        "--tiny",
        action="store_true",
        help="two speeds, coarse grid, loose tolerances (tests, smoke runs)",
    )
    add_run_options(parser)
    parser.set_defaults(handler=run_study)
