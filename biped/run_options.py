"""The run options shared by ``optimize``, ``springs``, ``table3`` and ``study``: one set of
flags, and the run configuration they give (a TOML file overridden by the flags)."""

from __future__ import annotations

import argparse
from typing import Any

from hzdwalk.hzd.gait_evaluator import MU0_BAUER2015
from hzdwalk.hzd.gait_program import DERIVATIVES
from hzdwalk.optim.run_config import CONFIG_KEYS, RunConfig, config_from_mapping, load_config
from hzdwalk.optim.spring_optimizer import SEARCHES
from hzdwalk.optim.spring_topologies import TRUNK_LEG_SIDES
from hzdwalk.robot import C_STAT_BAUER2015


def args_beta(args: argparse.Namespace) -> list[str]:
    """The ``--beta NAME=VALUE`` options given."""
    return list(getattr(args, "beta", None) or [])


#: Run-config keys that are also flags (same name, ``-`` for ``_``); the rest are set in the
#: TOML only: ``beta`` (``--beta NAME=VALUE``), ``resume`` (a switch), ``optimizer`` (its
#: own flags below) and ``degree``.
CONFIG_ONLY = ("beta", "resume", "quiet", "optimizer", "degree")
FLAG_KEYS = tuple(key for key in CONFIG_KEYS if key not in CONFIG_ONLY)


def config_from_args(args: argparse.Namespace, **fixed: Any) -> RunConfig:
    """Config file (if any) overridden by the options given on the command line."""
    base = load_config(args.config) if getattr(args, "config", None) else RunConfig()
    given: dict[str, Any] = {}
    for key in FLAG_KEYS:
        value = getattr(args, key, None)
        if value is not None:
            given[key] = value
    for switch in ("resume", "quiet"):
        if getattr(args, switch, False):
            given[switch] = True
    beta = dict(base.beta)
    for item in args_beta(args):
        name, _, value = item.partition("=")
        try:
            beta[name] = float(value)
        except ValueError:
            from hzdwalk.optim.exceptions import ConfigError

            raise ConfigError(f"beta.{name}", value, "NAME=VALUE with a number") from None
    if "topology" in given and given["topology"] != base.topology and not args_beta(args):
        beta = {}  # the config's spring parameters belong to its own topology
    if beta != base.beta:
        given["beta"] = beta
    optimizer = {}
    for key in ("method", "multistart", "derivatives"):
        value = getattr(args, key, None)
        if value is not None:
            optimizer[key] = value
    if optimizer:
        given["optimizer"] = optimizer
    given.update(fixed)
    return config_from_mapping(given, base)


def add_model_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--config", help="TOML run configuration (options below override it)")
    parser.add_argument("--robot", help="bundled robot name or URDF path (default bauer2015)")
    parser.add_argument(
        "--mu0", type=float, help=f"coefficient of static friction ({MU0_BAUER2015:g})"
    )
    parser.add_argument(
        "--c-stat", dest="c_stat", type=float, help=f"W/(N m)^2 ({C_STAT_BAUER2015:g})"
    )
    parser.add_argument("--damping", type=float, help="joint damping d_J [N m s/rad] (0)")
    parser.add_argument(
        "--slope", type=float, help="ground slope [rad], uphill > 0, speed along it (0)"
    )
    parser.add_argument("--n-theta", dest="n_theta", type=int, help="quadrature samples (401)")
    parser.add_argument("--method", help="scipy method: SLSQP (default) or trust-constr")
    parser.add_argument("--multistart", type=int, help="extra perturbed starts per speed")
    parser.add_argument(
        "--trunk-leg-sides",
        dest="trunk_leg_sides",
        choices=TRUNK_LEG_SIDES,
        help="side of phi_0 the paper's k+/nu+ of a trunk-leg spring act on: swapped "
        "(default: below phi_0, the reading that reproduces Table 3) or printed (Eq. 37)",
    )
    parser.add_argument(
        "--derivatives",
        choices=DERIVATIVES,
        help="exact (generated from the one definition, default) or fd (finite "
        "differences, to compare)",
    )


def add_run_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--speeds", type=float, nargs="+", help="speeds of the mean [m/s]")
    parser.add_argument(
        "--search",
        choices=SEARCHES,
        help="outer search over the springs: global (space-filling starts, speed "
        "continuation, then pattern search; default) or pattern (the paper's, from the start)",
    )
    parser.add_argument("--tol-mesh", dest="tol_mesh", type=float, help="TolMesh (1e-5)")
    parser.add_argument(
        "--min-decrease",
        dest="min_decrease",
        type=float,
        help="the pattern search moves only for a mean c_T lower by more than this "
        "(1e-6; 0: any decrease, the paper's rule)",
    )
    parser.add_argument("--mesh", type=float, help="initial mesh, scaled parameters (0.25)")
    parser.add_argument(
        "--no-speed-continuation",
        dest="speed_continuation",
        action="store_false",
        default=None,
        help="skip the continuation of gaits over neighbouring speeds",
    )
    parser.add_argument("--max-polls", dest="max_polls", type=int, help="poll limit (500)")
    add_executor_options(parser)
    parser.add_argument("--resume", action="store_true", help="continue from the checkpoint")
    parser.add_argument("--no-verify", action="store_true", help="skip gait simulations")


def add_executor_options(parser: argparse.ArgumentParser) -> None:
    """Where a command's solves run and whether it reports progress: ``--workers``,
    ``--scheduler``, ``--quiet``."""
    parser.add_argument("--workers", type=int, help="local worker processes (all cores)")
    parser.add_argument("--scheduler", help="Dask scheduler address tcp://HOST:PORT")
    parser.add_argument(
        "--quiet", action="store_true", help="no progress lines (for logs; the summary prints)"
    )
