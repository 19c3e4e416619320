"""Property-based fuzzing of the files a user hands the command line (hypothesis).

Valid gait files, run configs and robot descriptions are mutated (a value replaced by an
arbitrary one, a key dropped or added, the text cut short); every mutant must end in exit 0
or 1 (it ran: 1 means a check failed), or in exit 2 with one line ``biped: error: ...``,
never a traceback, and within a time bound (a hang fails the example).
"""

from __future__ import annotations

import json
import math
import signal
from contextlib import contextmanager
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from hzdwalk.biped.cli import main
from hzdwalk.robot import bundled_urdf_path

ROOT = Path(__file__).resolve().parents[1]
GAIT = ROOT / "results" / "table3" / "lin-ll" / "gaits" / "lin-ll_v1.00.json"
RABBIT = bundled_urdf_path("rabbit5")
#: Seconds one mutant may take (an evaluation or a description check takes < 1 s).
TIME_BOUND = 30
FUZZ = settings(
    max_examples=25,
    deadline=None,  # the time bound below is enforced with an alarm instead
    derandomize=True,  # seeded: the same mutants on every run
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)

#: Arbitrary values of the kinds JSON and TOML can hold (and a few that break readers).
SCALARS = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(min_value=-(10**12), max_value=10**12),
    st.sampled_from([0, -1, 10**9, 2**63]),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=12),
)
VALUES = st.recursive(
    SCALARS,
    lambda inner: (
        st.lists(inner, max_size=5) | st.dictionaries(st.text(max_size=6), inner, max_size=3)
    ),
    max_leaves=12,
)


@contextmanager
def time_bound(seconds: int):
    """Fail instead of hanging: SIGALRM after ``seconds``."""

    def expire(signum, frame):
        raise TimeoutError(f"no answer within {seconds} s")

    previous = signal.signal(signal.SIGALRM, expire)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)


def run_cli(argv, capsys) -> None:
    """The mutant's run ends in 0 / 1, or in 2 with one error line; no traceback."""
    capsys.readouterr()
    with time_bound(TIME_BOUND):
        code = main(argv)
    err = capsys.readouterr().err.strip()
    assert "Traceback" not in err, err
    assert code in (0, 1, 2), code
    if code == 2:
        assert err.startswith("biped: error:") and len(err.splitlines()) == 1, err


def _toml_value(value) -> str:
    """A value in TOML syntax (what TOML cannot hold becomes a string)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value) if -(2**63) <= value < 2**63 else json.dumps(str(value))
    if isinstance(value, float):
        return (
            "nan"
            if math.isnan(value)
            else ("inf" if value > 0 else "-inf")
            if math.isinf(value)
            else repr(value)
        )
    if isinstance(value, list):
        return "[" + ", ".join(_toml_value(v) for v in value if v is not None) + "]"
    if isinstance(value, dict):
        items = (f"{json.dumps(k)} = {_toml_value(v)}" for k, v in value.items() if v is not None)
        return "{ " + ", ".join(items) + " }"
    return json.dumps("" if value is None else str(value))


def _mutate_mapping(data: dict, draw) -> dict:
    """Replace, drop or add one (possibly nested) entry of a JSON-like mapping."""
    data = json.loads(json.dumps(data))
    target, key = data, None
    while True:
        keys = list(target) if isinstance(target, dict) else list(range(len(target)))
        if not keys:
            break
        key = draw(st.sampled_from(keys))
        if isinstance(target[key], (dict, list)) and target[key] and draw(st.booleans()):
            target = target[key]
            continue
        break
    action = draw(st.sampled_from(["replace", "drop", "add"]))
    if action == "add" and isinstance(target, dict):
        target[draw(st.text(min_size=1, max_size=8))] = draw(VALUES)
    elif action == "drop" and key is not None:
        del target[key]
    elif key is not None:
        target[key] = draw(VALUES)
    return data


@FUZZ
@given(data=st.data())
def test_mutated_gait_files(data, tmp_path, capsys):
    original = json.loads(GAIT.read_text())
    path = tmp_path / "gait.json"
    if data.draw(st.booleans()):
        text = json.dumps(_mutate_mapping(original, data.draw), allow_nan=True)
    else:  # cut short or with a byte flipped
        text = GAIT.read_text()
        cut = data.draw(st.integers(0, len(text)))
        text = text[:cut] + data.draw(st.text(max_size=3))
    path.write_text(text, encoding="utf-8", errors="surrogateescape")
    run_cli(["evaluate", str(path)], capsys)


CONFIG = {
    "robot": "bauer2015",
    "topology": "lin-ll",
    "speeds": [0.8, 1.2],
    "tol_mesh": 5.0,
    "workers": 1,
    "n_theta": 101,
    "beta": {"k_ll": 400.0},
    "optimizer": {"max_iterations": 50, "multistart": 0},
}


def _toml(data: dict) -> str:
    tables = {k: v for k, v in data.items() if isinstance(v, dict)}
    lines = [f"{json.dumps(k)} = {_toml_value(v)}" for k, v in data.items() if k not in tables]
    for name, table in tables.items():
        lines.append(f"[{json.dumps(name)}]")
        lines += [f"{json.dumps(k)} = {_toml_value(v)}" for k, v in table.items()]
    return "\n".join(lines) + "\n"


@FUZZ
@given(data=st.data())
def test_mutated_run_configs(data, tmp_path, capsys):
    path = tmp_path / "run.toml"
    path.write_text(_toml(_mutate_mapping(CONFIG, data.draw)))
    run_cli(["springs", "--config", str(path), "--check", "--out", str(tmp_path / "o")], capsys)


@FUZZ
@given(data=st.data())
def test_mutated_robot_descriptions(data, tmp_path, capsys):
    (tmp_path / "rabbit5.urdf").write_text(RABBIT.read_text())
    lines = [
        line
        for line in RABBIT.with_suffix(".toml").read_text().splitlines()
        if "=" in line and not line.startswith("#")
    ]
    index = data.draw(st.integers(0, len(lines) - 1))
    key = lines[index].split("=", 1)[0].strip()
    action = data.draw(st.sampled_from(["replace", "drop"]))
    if action == "replace":  # any value, or names with markup, huge or empty
        value = data.draw(st.one_of(VALUES, NAMES, st.lists(NAMES, max_size=3)))
        lines[index] = f"{key} = {_toml_value(value)}"
    else:
        del lines[index]
    (tmp_path / "rabbit5.toml").write_text("\n".join(lines) + "\n")
    run_cli(["info", str(tmp_path / "rabbit5.urdf")], capsys)


@pytest.mark.parametrize("name", ["gait", "config"])
def test_the_unmutated_inputs_are_accepted(name, tmp_path, capsys):
    """The fuzzers start from inputs that run (else every mutant would fail early)."""
    if name == "gait":
        assert main(["evaluate", str(GAIT)]) == 0
    else:
        path = tmp_path / "run.toml"
        path.write_text(_toml(CONFIG))
        assert main(["springs", "--config", str(path), "--check", "--out", str(tmp_path)]) == 0


#: Markup, huge and odd names a URDF attribute may hold.
NAMES = st.one_of(
    st.text(max_size=12),
    st.sampled_from(["trunk</script><script>x=1</script>", "a" * 5000, "", "hip_1", "foot_2"]),
)


@FUZZ
@given(data=st.data())
def test_mutated_urdfs(data, tmp_path, capsys):
    """RABBIT's URDF with one attribute replaced (a name, a number, an axis, a type), an
    element dropped or duplicated, nesting added, or the text cut short; with its TOML."""
    import xml.etree.ElementTree as ET

    root = ET.fromstring(RABBIT.read_text())
    elements = list(root.iter())
    element = elements[data.draw(st.integers(1, len(elements) - 1))]
    action = data.draw(st.sampled_from(["attribute", "drop", "duplicate", "nest", "cut"]))
    text = ""
    if action == "attribute" and element.attrib:
        key = data.draw(st.sampled_from(sorted(element.attrib)))
        value = data.draw(st.one_of(NAMES, SCALARS.map(str)))
        element.set(key, value)
    elif action in ("drop", "duplicate"):
        parent = next(p for p in root.iter() if element in list(p))
        if action == "drop":
            parent.remove(element)
        else:
            parent.append(element)
    if action == "cut":
        full = RABBIT.read_text()
        text = full[: data.draw(st.integers(0, len(full)))]
    else:
        text = ET.tostring(root, encoding="unicode")
    if action == "nest":  # as text: ElementTree itself cannot write 10,000 levels
        depth = data.draw(st.sampled_from([10, 100, 10_000]))
        text = text.replace("</robot>", "<n>" * depth + "</n>" * depth + "</robot>")
    (tmp_path / "rabbit5.urdf").write_text(text, encoding="utf-8", errors="surrogateescape")
    (tmp_path / "rabbit5.toml").write_text(RABBIT.with_suffix(".toml").read_text())
    run_cli(["info", str(tmp_path / "rabbit5.urdf")], capsys)


API_ERRORS: tuple[type[BaseException], ...] = ()


def _api_errors() -> tuple[type[BaseException], ...]:
    from hzdwalk.hzd import HzdError
    from hzdwalk.optim.exceptions import OptimError
    from hzdwalk.robot import RobotError

    return (HzdError, OptimError, RobotError)


@FUZZ
@given(data=st.data())
def test_python_api_with_mutated_arguments(data):
    """The public entry points called with arbitrary arguments in place of one: a result,
    or one of the package's own errors (a data-carrying error with a message), never an
    AttributeError or a traceback from inside; within the time bound."""
    from hzdwalk.hzd import GaitEvaluator, ModelSettings, symmetric_gait
    from hzdwalk.optim.gait_optimizer import OptimizerOptions, optimize_gait
    from hzdwalk.robot import load_biped

    biped = load_biped("bauer2015")
    evaluator = GaitEvaluator(biped, ModelSettings(), n_theta=101)
    params = symmetric_gait(biped)
    calls = {
        "GaitEvaluator": lambda a: GaitEvaluator(*a),
        "evaluate": lambda a: evaluator.evaluate(*a),
        "optimize_gait": lambda a: optimize_gait(*a),
        "ModelSettings": lambda a: ModelSettings(*a),
    }
    valid = {
        "GaitEvaluator": [biped, ModelSettings(), 101],
        "evaluate": [params, 1.0],
        "optimize_gait": [evaluator, 1.0, None, OptimizerOptions(max_iterations=2)],
        "ModelSettings": [(), 0.0, 0.00181, 0.6],
    }
    name = data.draw(st.sampled_from(sorted(calls)))
    arguments = list(valid[name])
    arguments[data.draw(st.integers(0, len(arguments) - 1))] = data.draw(VALUES)
    with time_bound(TIME_BOUND):
        try:
            calls[name](arguments)
        except _api_errors() as error:
            assert str(error) and "\n" not in str(error), repr(error)
