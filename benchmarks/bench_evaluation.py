"""Benchmark: one gait evaluation at n_theta = 401 against a closed-form numpy evaluation.

Prints, measured in this one run: time per evaluation of ``hzd.GaitEvaluator.evaluate``,
of the tests' independent closed-form numpy evaluation of the same gait (the reference),
their ratio, and for comparison the cost of calling the Pinocchio stance path once per
sample. Run: ``make bench`` or ``.venv/bin/python benchmarks/bench_evaluation.py``.
"""

from __future__ import annotations

import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from closed_form_3link import ThreeLink
from closed_form_hzd import ClosedFormGait

from hzd import GaitEvaluator, symmetric_gait
from robot import load_biped


def per_call(function, repeats: int = 7, number: int = 200) -> float:
    """Median over ``repeats`` of the mean time of ``number`` calls [s]."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        for _ in range(number):
            function()
        times.append((time.perf_counter() - start) / number)
    return statistics.median(times)


def main() -> None:
    biped = load_biped("bauer2015")
    evaluator = GaitEvaluator(biped, n_theta=401)
    params = symmetric_gait(biped, 0.2, -0.1)
    reference = ClosedFormGait(ThreeLink(), n_theta=401)
    ours = per_call(lambda: evaluator.evaluate(params))
    closed = per_call(
        lambda: reference.evaluate(params.alpha, params.theta_minus, params.theta_plus)
    )
    e = evaluator.evaluate(params)
    batch = [params] * 22  # a finite-difference sweep of the 21 free parameters
    batched = per_call(lambda: evaluator.evaluate_batch(batch), repeats=5, number=20) / 22
    pinocchio_loop = per_call(
        lambda: [biped.stance_terms(q, dq) for q, dq in zip(e.q, e.dq, strict=True)],
        repeats=3,
        number=5,
    )
    print("gait evaluation, n_theta = 401 (median of 7 x 200 calls, this machine)")
    print(f"  hzd.GaitEvaluator.evaluate      {ours * 1e3:8.3f} ms")
    print(f"  closed-form numpy reference     {closed * 1e3:8.3f} ms")
    print(f"  ratio ours / closed form        {ours / closed:8.2f}")
    print(f"  batched, 22 gaits per call      {batched * 1e3:8.3f} ms per gait")
    print(f"  (Pinocchio stance_terms x 401   {pinocchio_loop * 1e3:8.3f} ms, for comparison)")


if __name__ == "__main__":
    main()
