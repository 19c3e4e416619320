"""Our mean cost of transport at the paper's optimal springs, for every row of Table 3.

Independent of our outer search: for each topology the motion is optimized at the ten
speeds with the paper's beta (no pattern search), improved by continuation over the
neighbouring speeds, and the mean c_T compared with the paper's. Checkpointed per row
(rerun with the same arguments to resume); writes ``OUT/summary.json`` and ``OUT/table.md``.

Run: ``.venv/bin/python examples/table3_at_paper_beta.py [--out DIR] [--workers N]
[--rows a,b]``.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Any

import numpy as np

from hzdwalk.hzd import write_json_atomic, write_text_atomic
from hzdwalk.optim.checkpoint import Checkpoint
from hzdwalk.optim.executors import make_executor
from hzdwalk.optim.run_settings import PAPER_SPEEDS, RunSettings
from hzdwalk.optim.spring_optimizer import optimize_springs
from hzdwalk.optim.spring_topologies import TOPOLOGIES


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="out/table3_paper_beta")
    parser.add_argument("--workers", type=int, default=None)
    parser.add_argument("--rows", help="comma-separated topologies (default: all)")
    args = parser.parse_args(argv)
    folder = Path(args.out)
    names = args.rows.split(",") if args.rows else list(TOPOLOGIES)
    settings = RunSettings()
    rows: list[dict[str, Any]] = []
    with make_executor(workers=args.workers) as executor:
        for name in names:
            topology = TOPOLOGIES[name]
            beta = np.array([topology.paper_beta[p] for p in topology.parameters])
            identity = {
                "settings": settings.to_dict(),
                "topology": name,
                "paper_beta": beta.tolist(),
            }
            path = folder / f"{name}.checkpoint.jsonl"
            checkpoint = Checkpoint(path, identity, resume=True)
            result = optimize_springs(
                topology,
                settings,
                PAPER_SPEEDS,
                beta,
                max_polls=0,
                executor=executor,
                checkpoint=checkpoint,
            )
            ours = result.mean_cost_of_transport
            rows.append(
                {
                    "topology": name,
                    "label": topology.label,
                    "paper_beta": topology.paper_beta,
                    "mean_cost_of_transport": ours,
                    "paper_mean_cost_of_transport": topology.paper_cost,
                    "deviation": ours / topology.paper_cost - 1,
                    "all_speeds_feasible": all(g.success for g in result.gaits.values()),
                    "per_speed": {f"{v:g}": g.cost_of_transport for v, g in result.gaits.items()},
                    "inner_solves": result.inner_solves + result.resumed_solves,
                }
            )
            print(
                f"{topology.label:<18} ours {ours:.4f}  paper {topology.paper_cost:.4f}  "
                f"{(ours / topology.paper_cost - 1) * 100:+.1f} %",
                flush=True,
            )
            write_json_atomic(folder / "summary.json", {"rows": rows})
    lines = [
        "| topology | mean c_T at the paper's beta, ours | paper | deviation |",
        "|---|---|---|---|",
    ]
    for r in rows:
        ok = "" if r["all_speeds_feasible"] else " (a speed infeasible)"
        lines.append(
            f"| {r['label']} | {r['mean_cost_of_transport']:.4f}{ok} | "
            f"{r['paper_mean_cost_of_transport']:.4f} | {r['deviation'] * 100:+.1f} % |"
        )
    write_text_atomic(folder / "table.md", "\n".join(lines) + "\n")
    return 0 if all(math.isfinite(r["mean_cost_of_transport"]) for r in rows) else 1


if __name__ == "__main__":
    raise SystemExit(main())
