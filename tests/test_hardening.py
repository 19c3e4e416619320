"""Hardening against what an adversarial user does: bounded workers, overlapping runs,
symbolic links, lost workers, unbounded reads, injected markup, colliding names.

Each case ends in one line and exit 2 (1 for an honest failed optimization), no traceback,
nothing lost, in bounded time.
"""

from __future__ import annotations

import fcntl
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

from hzdwalk.biped.cli import main
from hzdwalk.optim import executors
from hzdwalk.optim.exceptions import ConfigError, RunLockedError
from hzdwalk.optim.run_lock import LOCK_NAME, run_lock


def _expect_error(argv, capsys, *fragments):
    try:
        code = main(argv)
    except SystemExit as stop:  # argparse's own errors (one line, see biped.cli)
        code = stop.code
    assert code == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("biped: error:") and "Traceback" not in err, err
    assert len(err.splitlines()) == 1, err
    for fragment in fragments:
        assert fragment in err, (fragment, err)


# ------------------------------------------------------------------ workers
@pytest.mark.parametrize("workers", ["40", "10000"])
def test_workers_beyond_the_machine_are_refused(workers, tmp_path, capsys):
    limit = executors.max_workers()
    argv = ["springs", "--check", "--topology", "none", "--out", str(tmp_path / "o")]
    _expect_error([*argv, "--workers", workers], capsys, f"1..{limit}", workers)


def test_workers_in_a_config_are_bounded(tmp_path, capsys):
    config = tmp_path / "run.toml"
    config.write_text('topology = "none"\nworkers = 1e23\n')
    _expect_error(["springs", "--check", "--config", str(config)], capsys, "workers")
    config.write_text('topology = "none"\nworkers = 100000\n')
    _expect_error(["springs", "--check", "--config", str(config)], capsys, "workers", "1..")


def test_make_executor_bounds_workers():
    with pytest.raises(ConfigError, match="workers"), executors.make_executor(workers=10**6):
        pass
    with pytest.raises(ConfigError, match="workers"), executors.make_executor(workers=True):
        pass


def test_a_killed_worker_is_one_line(tmp_path):
    """SIGKILL of a pool worker in the middle of a solve: one line naming it, the finished
    solves kept for --resume, no BrokenProcessPool traceback."""
    out = tmp_path / "out"
    command = [
        sys.executable, "-m", "hzdwalk.biped", "springs", "--topology", "lin-ll",
        "--beta", "k_ll=600", "--speeds", "0.8", "1.2", "--search", "pattern",
        "--mesh", "0.1", "--tol-mesh", "0.01", "--workers", "2", "--no-verify",
        "--out", str(out),
    ]  # fmt: skip
    process = subprocess.Popen(command, stderr=subprocess.PIPE, stdout=subprocess.DEVNULL)
    _wait_for_lines(process, out / "lin-ll.checkpoint.jsonl", 3)
    workers = [
        int(p.name)
        for p in Path("/proc").iterdir()
        if p.name.isdigit() and _parent(p) == process.pid
    ]
    assert workers
    os.kill(workers[0], 9)
    _, err = process.communicate(timeout=60)
    message = err.decode().strip().splitlines()
    assert process.returncode == 2, message
    assert "Traceback" not in err.decode(), message
    assert message[-1].startswith("biped: error: a worker process ended"), message
    assert "--resume" in message[-1]


def _wait_for_lines(process: subprocess.Popen, path: Path, count: int) -> None:
    """Until ``path`` (a checkpoint) has ``count`` lines (failing if the run stops)."""
    deadline = time.monotonic() + 120
    while not path.is_file() or len(path.read_bytes().splitlines()) < count:
        assert process.poll() is None and time.monotonic() < deadline, "no progress"
        time.sleep(0.02)


def _parent(proc: Path) -> int:
    try:
        return int((proc / "stat").read_text().rsplit(")", 1)[1].split()[1])
    except (OSError, IndexError, ValueError):
        return -1


# ------------------------------------------------------------------ output folders
def _hold_lock_elsewhere(folder: Path, name: str = LOCK_NAME) -> subprocess.Popen:
    """Another process holding the lock file ``folder/name`` (as a live run does)."""
    folder.mkdir(parents=True, exist_ok=True)
    code = (
        "import fcntl, os, sys, time\n"
        f"fd = os.open({str(folder / name)!r}, os.O_RDWR | os.O_CREAT)\n"
        "fcntl.flock(fd, fcntl.LOCK_EX)\n"
        "os.write(fd, str(os.getpid()).encode())\n"
        "print('locked', flush=True)\n"
        "time.sleep(60)\n"
    )
    holder = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    assert holder.stdout and holder.stdout.readline().strip() == "locked"
    return holder


def test_a_folder_inside_a_running_folder_is_refused(tmp_path):
    holder = _hold_lock_elsewhere(tmp_path / "T")
    try:
        with pytest.raises(RunLockedError, match="in use by another run"):  # noqa: SIM117
            with run_lock(tmp_path / "T" / "lin-ll"):
                pass
    finally:
        holder.kill()
        holder.wait()
    with run_lock(tmp_path / "T" / "lin-ll"):  # the holder ended: free again
        pass


def test_a_folder_around_a_running_folder_is_refused(tmp_path, capsys):
    holder = _hold_lock_elsewhere(tmp_path / "T" / "lin-ll")
    try:
        _expect_error(
            ["table3", "--out", str(tmp_path / "T"), "--rows", "none", "--no-verify"],
            capsys,
            "in use by another run",
            "lin-ll",
        )
    finally:
        holder.kill()
        holder.wait()


def test_a_run_lock_that_is_a_symbolic_link_is_refused(tmp_path, capsys):
    victim = tmp_path / "precious.txt"
    victim.write_text("keep me")
    folder = tmp_path / "out"
    folder.mkdir()
    (folder / LOCK_NAME).symlink_to(victim)
    _expect_error(
        ["springs", "--topology", "none", "--speeds", "0.8", "--out", str(folder)],
        capsys,
        "symbolic link",
    )
    assert victim.read_text() == "keep me"


def test_forked_children_do_not_keep_the_run_lock(tmp_path):
    """A child forked while the lock is held and left running (an orphan) does not keep
    the folder locked once its parent's run has ended."""
    from hzdwalk.optim.run_lock import release_inherited_locks

    folder = tmp_path / "out"
    ready, told = os.pipe()
    with run_lock(folder):
        pid = os.fork()
        if pid == 0:  # the child: as a pool worker starts
            release_inherited_locks()
            os.write(told, b"1")
            time.sleep(3)
            os._exit(0)
        assert os.read(ready, 1) == b"1"
    try:
        descriptor = os.open(folder / LOCK_NAME, os.O_RDWR)
        fcntl.flock(descriptor, fcntl.LOCK_EX | fcntl.LOCK_NB)  # raises if still held
        os.close(descriptor)
    finally:
        os.kill(pid, 9)
        os.waitpid(pid, 0)


# ------------------------------------------------------------------ bounded reads
def _bad_file(tmp_path: Path, kind: str) -> str:
    if kind == "fifo":
        path = tmp_path / "pipe.json"
        os.mkfifo(path)
        return str(path)
    if kind == "device":
        return "/dev/zero"
    if kind == "link to a device":
        path = tmp_path / "zero.json"
        path.symlink_to("/dev/zero")
        return str(path)
    raise AssertionError(kind)


KINDS = ["fifo", "device", "link to a device"]


@pytest.mark.parametrize("kind", KINDS)
def test_special_files_as_inputs_are_refused_without_blocking(kind, tmp_path, capsys):
    path = _bad_file(tmp_path, kind)
    started = time.monotonic()
    _expect_error(["evaluate", path], capsys, "not a regular file")
    _expect_error(["simulate", path], capsys, "not a regular file")
    _expect_error(["springs", "--check", "--config", path], capsys, "not a regular file")
    _expect_error(["info", path], capsys, "URDF")  # not a robot file: one line as well
    assert time.monotonic() - started < 20


def test_description_toml_that_is_a_fifo_is_refused(tmp_path, capsys):
    from hzdwalk.robot import bundled_urdf_path

    urdf = tmp_path / "walker.urdf"
    urdf.write_text(bundled_urdf_path("bauer2015").read_text())
    os.mkfifo(tmp_path / "walker.toml")
    _expect_error(["info", str(urdf)], capsys, "not a regular file")


def test_inputs_above_the_size_limit_are_refused_before_parsing(tmp_path, capsys, monkeypatch):
    from hzdwalk.robot import input_file

    monkeypatch.setattr(input_file, "MAX_INPUT_BYTES", 1000)
    path = tmp_path / "big.json"
    path.write_text(" " * 2000 + "{}")
    _expect_error(["evaluate", str(path)], capsys, "larger than the 1000 bytes")
    config = tmp_path / "big.toml"
    config.write_text("# " + "x" * 2000 + '\ntopology = "none"\n')
    _expect_error(["springs", "--check", "--config", str(config)], capsys, "larger than")


def test_deeply_nested_inputs_are_one_line(tmp_path, capsys):
    gait = tmp_path / "deep.json"
    gait.write_text("[" * 50_000 + "]" * 50_000)
    _expect_error(["evaluate", str(gait)], capsys, "nested too deeply")
    config = tmp_path / "deep.toml"
    config.write_text("x = " + "[" * 50_000 + "]" * 50_000 + "\n")
    _expect_error(["springs", "--check", "--config", str(config)], capsys, "config")


def test_optimize_without_a_periodic_orbit_is_an_honest_failure(tmp_path, capsys):
    """--speed 0.001: no feasible gait, no orbit to simulate; exit 1 with the failed file
    beside the requested one (was a KeyError traceback after writing it)."""
    out = tmp_path / "g.json"
    assert main(["optimize", "--speed", "0.001", "--out", str(out)]) == 1
    captured = capsys.readouterr()
    assert "Traceback" not in captured.err
    assert "NOT feasible" in captured.out and "not run (no periodic orbit" in captured.out
    assert not out.exists() and (tmp_path / "g.failed.json").is_file()


# ------------------------------------------------------------------ HTML
MARKUP = "trunk</script><script>window.pwned=1</script><b>"


def test_names_with_markup_cannot_inject_script_into_the_playback(tmp_path):
    """A link named ``trunk</script><script>...`` (escaped in the URDF, as XML requires):
    the show HTML keeps exactly its own three script elements, the meta block parses back
    to the names as they are, and the title is text."""
    import html
    import re
    from xml.sax.saxutils import quoteattr

    from hzdwalk.robot import bundled_urdf_path
    from hzdwalk.viz import show_html

    urdf = bundled_urdf_path("bauer2015").read_text().replace('"trunk"', quoteattr(MARKUP))
    robot = tmp_path / f"{MARKUP.replace('/', '_')}.urdf"
    robot.write_text(urdf)
    page = show_html(str(robot), tmp_path / "show.html").read_text()
    assert page.count("<script") == 3 and page.count("</script>") == 3, "injected script"
    title = re.search(r"<title>(.*?)</title>", page, flags=re.DOTALL)
    assert title and "<" not in title.group(1) and MARKUP[:5] in html.unescape(title.group(1))
    meta = re.search(r'<script type="application/json" id="[^"]+">(.*?)</script>', page)
    assert meta and any(MARKUP in name for name in json.loads(meta.group(1))["objects"])


def test_figure_index_escapes_file_names(tmp_path):
    from hzdwalk.viz.figures import write_index

    figure = tmp_path / f"{MARKUP.replace('/', '_')}.png"
    page = write_index(tmp_path, [figure], []).read_text()
    assert "<script>" not in page and "<b>" not in page


# ------------------------------------------------------------------ names
def test_speeds_that_round_alike_get_their_own_gait_files():
    from hzdwalk.hzd.gait_file import gait_file_name

    names = {gait_file_name("lin-ll", v) for v in (0.8, 0.801, 0.804, 1.0, 2.2)}
    assert len(names) == 5
    assert gait_file_name("lin-ll", 1.0) == "lin-ll_v1.00.json"  # committed results' names
    assert gait_file_name("none", 1.2, decimals=1) == "none_v1.2.json"
    assert gait_file_name("none", 0.801) == "none_v0.801.json"


def test_an_output_that_is_an_input_is_refused(tmp_path, capsys):
    from hzdwalk.hzd import GaitCase, ModelSettings, symmetric_gait
    from hzdwalk.robot import bundled_urdf_path, load_biped

    biped = load_biped("bauer2015")
    gait = GaitCase("bauer2015", biped, symmetric_gait(biped), ModelSettings()).save(
        tmp_path / "G.json"
    )
    before = gait.read_bytes()
    _expect_error(["replay", str(gait), "--html", str(gait)], capsys, "is the input")
    assert gait.read_bytes() == before
    urdf = tmp_path / "R.urdf"
    urdf.write_text(bundled_urdf_path("bauer2015").read_text())
    _expect_error(["show", str(urdf), "--html", str(urdf)], capsys, "is the input")
    config = tmp_path / "run.toml"
    config.write_text("speed = 1.0\n")
    args = ["optimize", "--config", str(config), "--out", str(config)]
    _expect_error(args, capsys, "is the input")
    assert config.read_text() == "speed = 1.0\n"
    _expect_error(["optimize", "--robot", str(urdf), "--speed", "1.0", "--out", str(urdf)],
                  capsys, "is the input")  # fmt: skip


def test_evaluate_exits_1_on_an_infeasible_gait(tmp_path, capsys):
    """As its help says: 0 feasible, 1 infeasible (was 0 for both)."""
    from hzdwalk.hzd import GaitCase, ModelSettings, symmetric_gait
    from hzdwalk.robot import load_biped

    committed = Path(__file__).resolve().parents[1] / "results" / "table3" / "lin-ll" / "gaits"
    assert main(["evaluate", str(committed / "lin-ll_v1.00.json")]) == 0
    biped = load_biped("bauer2015")
    params = symmetric_gait(biped, half_angle=0.6, trunk_lean=0.5)  # far from any gait
    path = GaitCase("bauer2015", biped, params, ModelSettings()).save(tmp_path / "bad.json")
    capsys.readouterr()
    assert main(["evaluate", str(path)]) == 1
    assert "feasible: False" in capsys.readouterr().out
    assert main(["evaluate", str(path), "--json"]) == 1


# ------------------------------------------------------------------ physical bounds
GAIT = Path(__file__).resolve().parents[1] / "results" / "table3" / "lin-ll" / "gaits"


@pytest.mark.parametrize(("option", "value"), [("--kp", "1e300"), ("--kd", "1e200")])
def test_huge_controller_gains_are_refused(option, value, capsys):
    _expect_error(["simulate", str(GAIT / "lin-ll_v1.00.json"), option, value], capsys, option)


def test_simulation_api_bounds_gains_and_stops_a_stiff_step(monkeypatch):
    """The Python API refuses gains beyond the limits, and a step whose integration takes
    more than the evaluation budget is stopped with a reason instead of running for ever."""
    from hzdwalk.hzd import GaitCase, InvalidGaitError
    from hzdwalk.hzd import full_order_simulation as simulation

    case = GaitCase.from_file(GAIT / "lin-ll_v1.00.json")
    with pytest.raises(InvalidGaitError, match="kp"):
        case.simulate(1, kp=1e300)
    monkeypatch.setattr(simulation, "MAX_RHS_EVALUATIONS", 50)
    started = time.monotonic()
    run = case.simulate(2)
    assert not run.success and "evaluations of the dynamics" in run.reason
    assert time.monotonic() - started < 10


@pytest.mark.parametrize(
    "option",
    [["--damping", "1e308"], ["--mu0", "1e300"], ["--c-stat", "1e300"]],
    ids=["damping", "mu0", "c_stat"],
)
def test_huge_physical_values_are_refused(option, tmp_path, capsys):
    argv = ["optimize", "--speed", "1.0", "--out", str(tmp_path / "g.json"), *option]
    _expect_error(argv, capsys, option[0].lstrip("-").replace("-", "_"))
    assert not (tmp_path / "g.json").exists()


@pytest.mark.parametrize(
    ("key", "value"),
    [("damping", 1e308), ("couplings", [{"kind": "leg_leg", "k_plus": 1e308, "k_minus": 1.0}])],
)
def test_huge_values_in_a_gait_file_are_refused(key, value, tmp_path, capsys):
    data = json.loads((GAIT / "lin-ll_v1.00.json").read_text())
    if key == "couplings":
        coupling = dict(data["couplings"][0])
        coupling["k_plus"] = 1e308
        value = [coupling]
    data[key] = value
    path = tmp_path / "huge.json"
    path.write_text(json.dumps(data))
    started = time.monotonic()
    _expect_error(["evaluate", str(path)], capsys)
    _expect_error(["simulate", str(path)], capsys)
    assert time.monotonic() - started < 20


# ------------------------------------------------------------------ types and values
def _gait_with(tmp_path: Path, text_change) -> str:
    text = text_change((GAIT / "lin-ll_v1.00.json").read_text())
    path = tmp_path / "changed.json"
    path.write_text(text)
    return str(path)


def _boolean_first_alpha(text: str) -> str:
    """The gait file with its first Bezier coefficient written as ``true``."""
    data = json.loads(text)
    first, *rows = data["alpha"]
    return json.dumps({**data, "alpha": [[True, *first[1:]], *rows]})


@pytest.mark.parametrize(
    ("change", "fragment"),
    [
        (lambda t: t[: t.rindex("}")] + ', "robot": "rabbit5"}', "appears twice"),
        (lambda t: t[: t.rindex("}")] + ', "x": ' + "9" * 5001 + "}", "not JSON"),
        (lambda t: _boolean_first_alpha(t), "alpha"),
        (lambda t: json.dumps({**json.loads(t), "theta_minus": "0.3"}), "theta_minus"),
    ],
    ids=["duplicate key", "5001-digit integer", "boolean alpha", "string number"],
)  # fmt: skip
def test_gait_file_types_are_checked(change, fragment, tmp_path, capsys):
    _expect_error(["evaluate", _gait_with(tmp_path, change)], capsys, fragment)


@pytest.mark.parametrize("speeds", ["[true, 0.8]", '["0.8"]', "0.8e400"])
def test_speeds_must_be_numbers(speeds, tmp_path, capsys):
    config = tmp_path / "run.toml"
    config.write_text(f'topology = "none"\nspeeds = {speeds}\n')
    _expect_error(["springs", "--check", "--config", str(config)], capsys, "speed")


def test_speeds_from_python_must_be_numbers():
    from hzdwalk.optim.run_settings import validate_speeds

    for bad in ([True, 0.8], ["0.8"], "0.8", [None]):
        with pytest.raises(ConfigError, match="speeds"):
            validate_speeds(bad)
    assert validate_speeds([0.8, 1]) == (0.8, 1.0)


def test_perturbation_and_rows_are_checked(tmp_path, capsys):
    gait = str(GAIT / "lin-ll_v1.00.json")
    _expect_error(["simulate", gait, "--perturb", "nan"], capsys, "--perturb")
    _expect_error(["replay", gait, "--from-simulation", "--perturb", "inf"], capsys, "--perturb")
    _expect_error(["table3", "--rows", "", "--out", str(tmp_path / "t")], capsys, "rows")
    _expect_error(["table3", "--rows", "none,", "--out", str(tmp_path / "t")], capsys, "rows")


@pytest.mark.parametrize("address", ["not a url", "tcp://", "http://127.0.0.1:80/x"])
def test_malformed_scheduler_addresses_are_one_line(address, tmp_path, capsys):
    argv = ["springs", "--topology", "none", "--speeds", "0.8", "--out", str(tmp_path / "s")]
    _expect_error([*argv, "--scheduler", address], capsys, "scheduler")


def test_a_scheduler_address_that_is_no_dask_scheduler_is_one_line():
    """A server on the port that answers at once with HTTP (distributed read its reply as
    a frame of 3 EiB and raised MemoryError): one line, within the connect timeout."""
    import socket
    import threading

    pytest.importorskip("distributed")
    listener = socket.create_server(("127.0.0.1", 0))
    listener.settimeout(0.2)
    stop = threading.Event()

    def answer_http() -> None:
        while not stop.is_set():
            try:
                connection, _ = listener.accept()
            except OSError:
                continue
            with connection:
                connection.sendall(b"HTTP/1.1 200 OK\r\nContent-Length: 2\r\n\r\nhi" * 64)

    thread = threading.Thread(target=answer_http, daemon=True)
    thread.start()
    try:
        address = f"tcp://127.0.0.1:{listener.getsockname()[1]}"
        started = time.monotonic()
        with pytest.raises(ConfigError, match="scheduler"):  # noqa: SIM117
            with executors.make_executor(scheduler=address, timeout=3.0):
                pass
        assert time.monotonic() - started < 10
    finally:
        stop.set()
        thread.join(timeout=5)
        listener.close()


# ------------------------------------------------------------------ checkpoints
def _checkpoint_with(tmp_path: Path, line: str) -> Path:
    from hzdwalk.optim.checkpoint import Checkpoint

    path = tmp_path / "c.jsonl"
    Checkpoint(path, {"run": 1})
    with open(path, "a") as handle:
        handle.write(line + "\n")
    return path


GOOD = {"key": "k", "success": True, "speed": 1.0, "beta": [900.0], "cost_of_transport": 0.05,
        "alpha": [[0.0]], "theta_minus": 0.1, "theta_plus": -0.1}  # fmt: skip


@pytest.mark.parametrize(
    "line",
    [
        "[1, 2, 3]",
        json.dumps({**GOOD, "speed": "fast"}),
        json.dumps({**GOOD, "cost_of_transport": float("nan")}),
        json.dumps({**GOOD, "beta": ["900"]}),
        json.dumps({**GOOD, "success": "yes"}),
    ],
    ids=["a list", "a string speed", "a NaN success", "a string beta", "a string success"],
)
def test_corrupt_checkpoint_lines_are_refused_by_number(line, tmp_path):
    from hzdwalk.optim.checkpoint import Checkpoint
    from hzdwalk.optim.exceptions import CheckpointError

    path = _checkpoint_with(tmp_path, line)
    with pytest.raises(CheckpointError, match="line 2 is corrupt"):
        Checkpoint(path, {"run": 1}, resume=True)
    assert Checkpoint(_checkpoint_with(tmp_path / "ok", json.dumps(GOOD)), {"run": 1},
                      resume=True).loaded == 1  # fmt: skip


def test_a_checkpoint_that_is_a_symbolic_link_is_refused(tmp_path):
    from hzdwalk.optim.checkpoint import Checkpoint
    from hzdwalk.optim.exceptions import CheckpointError

    victim = tmp_path / "precious.txt"
    victim.write_text("keep me")
    link = tmp_path / "c.jsonl"
    link.symlink_to(victim)
    with pytest.raises(CheckpointError, match="symbolic link"):
        Checkpoint(link, {"run": 1}, resume=True)
    assert victim.read_text() == "keep me"


# ------------------------------------------------------------------ result files read back
@pytest.mark.parametrize(
    "content",
    ["{not json", "[1, 2]", '{"topology": "lin-ll", "beta": {}, "speeds": [[1]]}',
     '{"topology": "lin-ll", "beta": {}, "speeds": [{"key": "k", "success": true, '
     '"speed": "fast", "beta": []}]}'],
    ids=["not JSON", "a list", "a speed that is a list", "a string speed"],
)  # fmt: skip
def test_corrupt_result_files_are_one_line(content, tmp_path, capsys):
    """An earlier row's summary that was cut or edited, read by table3 (resuming other rows)
    and by figures: one line naming the file."""
    row = tmp_path / "T" / "lin-ll"
    row.mkdir(parents=True)
    (row / "springs_lin-ll.json").write_text(content)
    _expect_error(["figures", str(tmp_path / "T"), "--out", str(tmp_path / "f")], capsys,
                  "springs_lin-ll.json")  # fmt: skip
    argv = ["table3", "--out", str(tmp_path / "T"), "--rows", "none", "--speeds", "0.8"]
    _expect_error([*argv, "--no-verify"], capsys, "springs_lin-ll.json")


def test_corrupt_table3_summary_is_one_line(tmp_path, capsys):
    import shutil

    shutil.copytree(GAIT.parents[1] / "none", tmp_path / "none")  # one committed row
    (tmp_path / "table3.json").write_text('{"rows": [{"topology": 3}]}')
    _expect_error(["figures", str(tmp_path), "--out", str(tmp_path / "f")], capsys,
                  "table3.json")  # fmt: skip


# ------------------------------------------------------------------ robots
def _robot_variant(tmp_path: Path, name: str, urdf_change=None, toml_change=None) -> str:
    from hzdwalk.robot import bundled_urdf_path

    source = bundled_urdf_path("rabbit5")
    urdf = source.read_text()
    (tmp_path / f"{name}.urdf").write_text(urdf_change(urdf) if urdf_change else urdf)
    toml = source.with_suffix(".toml").read_text()
    (tmp_path / f"{name}.toml").write_text(toml_change(toml) if toml_change else toml)
    return str(tmp_path / f"{name}.urdf")


ROBOT_VARIANTS = {
    "mimic joint": (
        lambda u: u.replace('<joint name="knee_2" type="revolute">',
                            '<joint name="knee_2" type="revolute"><mimic joint="knee_1"/>', 1),
        None, "mimic"),
    "huge mass": (lambda u: u.replace('<mass value="12', '<mass value="1e308', 1), None, "mass"),
    "deep nesting": (
        lambda u: u.replace("</robot>", "<a>" * 100_000 + "</a>" * 100_000 + "</robot>"),
        None, "nested deeper"),
    "unknown coupling": (None, lambda t: t.replace('couplings = ["leg_leg", "trunk_leg",',
                                                   'couplings = ["elbow",'), "elbow"),
    "a hip twice": (None, lambda t: t.replace('hips = ["hip_1", "hip_2"]',
                                              'hips = ["hip_1", "hip_1"]'), "appears twice"),
    "an actuated joint twice": (
        None, lambda t: t.replace('"hip_2", "knee_2"]', '"hip_2", "hip_2"]', 1), "appears twice"),
    "a base joint actuated": (
        None, lambda t: t.replace('"hip_2", "knee_2"]', '"hip_2", "knee_2", "base_pitch"]', 1),
        "base joint"),
}  # fmt: skip


@pytest.mark.parametrize("variant", list(ROBOT_VARIANTS))
def test_robot_files_are_checked(variant, tmp_path, capsys):
    urdf_change, toml_change, fragment = ROBOT_VARIANTS[variant]
    path = _robot_variant(tmp_path, "walker", urdf_change, toml_change)
    _expect_error(["info", path], capsys, fragment)


# ------------------------------------------------------------------ the Python API
def test_python_api_names_wrong_argument_types():
    from hzdwalk.hzd import ArgumentTypeError, GaitEvaluator, ModelSettings, symmetric_gait
    from hzdwalk.optim.gait_optimizer import optimize_gait
    from hzdwalk.robot import load_biped

    biped = load_biped("bauer2015")
    evaluator = GaitEvaluator(biped, ModelSettings(), n_theta=101)
    params = symmetric_gait(biped)
    cases = [
        (lambda: evaluator.evaluate(None, 1.0), "params"),
        (lambda: evaluator.evaluate(params, "1.0"), "target_speed"),
        (lambda: optimize_gait(evaluator, "1.2"), "speed"),
        (lambda: optimize_gait(evaluator, True), "speed"),
        (lambda: optimize_gait(evaluator, 1.2, options={"max_iterations": 3}), "options"),
        (lambda: optimize_gait(evaluator, 1.2, initial=[1, 2]), "initial"),
        (lambda: GaitEvaluator(biped, {"damping": 1}), "settings"),
        (lambda: GaitEvaluator("bauer2015"), "biped"),
    ]
    for call, name in cases:
        with pytest.raises(ArgumentTypeError, match=f"invalid {name} ="):
            call()


def test_two_optimize_runs_into_one_file_are_refused(tmp_path, capsys):
    """The second run is refused while the first holds the file (was: both ran, one lost)."""
    from hzdwalk.optim.run_lock import output_lock

    out = tmp_path / "g.json"
    holder = _hold_lock_elsewhere(tmp_path, f".{out.name}.lock")
    try:
        _expect_error(["optimize", "--speed", "1.0", "--out", str(out)], capsys, "in use")
    finally:
        holder.kill()
        holder.wait()
    with output_lock(out):  # free again once the other run ended
        pass


def test_an_output_file_inside_a_running_folder_is_refused(tmp_path, capsys):
    holder = _hold_lock_elsewhere(tmp_path / "T")
    try:
        out = tmp_path / "T" / "g.json"
        _expect_error(["optimize", "--speed", "1.0", "--out", str(out)], capsys, "in use")
    finally:
        holder.kill()
        holder.wait()


def test_a_rerun_at_other_speeds_leaves_no_stale_gait_files(tmp_path):
    from hzdwalk.optim.spring_run import _remove_stale_gaits

    gaits = tmp_path / "gaits"
    gaits.mkdir()
    for name in ("none_v0.80.json", "none_v1.20.json", "lin-ll_v0.80.json", "notes.txt"):
        (gaits / name).write_text("{}")
    _remove_stale_gaits(gaits, "none", {"1.2": {"file": "gaits/none_v1.20.json"}})
    assert sorted(p.name for p in gaits.iterdir()) == [
        "lin-ll_v0.80.json", "none_v1.20.json", "notes.txt"
    ]  # fmt: skip


def test_waits_on_solves_end_when_the_pool_stops():
    """A thread waiting on a solve whose worker is gone (a future that never resolves) ends
    within a poll once its pool stops, instead of waiting for the stall timeout."""
    import concurrent.futures as cf
    import threading

    from hzdwalk.optim.exceptions import RunStoppedError

    class Pool:  # what make_executor attaches to its process pool
        hzdwalk_stopping = threading.Event()

    never: cf.Future = cf.Future()
    outcome: list[BaseException] = []

    def wait_for_it() -> None:
        try:
            list(executors.as_completed([never], stall_timeout=600.0, executor=Pool()))
        except BaseException as error:
            outcome.append(error)

    thread = threading.Thread(target=wait_for_it)
    thread.start()
    time.sleep(0.3)
    assert thread.is_alive()
    started = time.monotonic()
    Pool.hzdwalk_stopping.set()
    thread.join(timeout=5)
    assert not thread.is_alive() and time.monotonic() - started < 1.0
    assert isinstance(outcome[0], RunStoppedError)


# ------------------------------------------------------------------ portable gait files
def test_gait_files_name_their_robot_relative_to_themselves(tmp_path, monkeypatch, capsys):
    """optimize --robot ../robots/w.urdf --out sub/g.json from one folder; the gait file
    evaluates from any other folder (it stored the path relative to the run's folder)."""
    from hzdwalk.hzd import GaitCase, ModelSettings, symmetric_gait
    from hzdwalk.robot import bundled_urdf_path, load_biped

    robots, work, elsewhere = tmp_path / "robots", tmp_path / "work", tmp_path / "elsewhere"
    for folder in (robots, work / "sub", elsewhere):
        folder.mkdir(parents=True)
    (robots / "w.urdf").write_text(bundled_urdf_path("bauer2015").read_text())
    monkeypatch.chdir(work)
    biped = load_biped("../robots/w.urdf")
    case = GaitCase("../robots/w.urdf", biped, symmetric_gait(biped), ModelSettings())
    path = case.save("sub/g.json")
    assert json.loads(path.read_text())["robot"] == "../../robots/w.urdf"
    monkeypatch.chdir(elsewhere)
    assert main(["evaluate", str(work / "sub" / "g.json")]) in (0, 1)
    assert "robot" in capsys.readouterr().out


# ------------------------------------------------------------------ messages
def test_a_checkpoint_of_other_settings_names_the_setting(tmp_path):
    from hzdwalk.optim.checkpoint import Checkpoint
    from hzdwalk.optim.exceptions import CheckpointError

    path = tmp_path / "c.jsonl"
    checkpoint = Checkpoint(path, {"settings": {"physics": {"damping": 0.0}}, "speeds": [1]})
    checkpoint._append(GOOD)
    with pytest.raises(CheckpointError, match=r"settings\.physics\.damping: 0\.0 -> 0\.5"):
        Checkpoint(path, {"settings": {"physics": {"damping": 0.5}}, "speeds": [1]}, resume=True)


def test_an_interrupted_run_prints_its_resume_command(tmp_path):
    import signal

    out = tmp_path / "out"
    command = [sys.executable, "-m", "hzdwalk.biped", "springs", "--topology", "lin-ll",
               "--speeds", "0.8", "1.2", "--search", "pattern", "--workers", "1",
               "--no-verify", "--out", str(out)]  # fmt: skip
    process = subprocess.Popen(command, stderr=subprocess.PIPE, stdout=subprocess.DEVNULL)
    _wait_for_lines(process, out / "lin-ll.checkpoint.jsonl", 2)
    process.send_signal(signal.SIGINT)
    _, err = process.communicate(timeout=30)
    last = err.decode().strip().splitlines()[-1]
    assert process.returncode == 130, last
    assert "continue with: biped springs" in last and last.endswith("--resume"), last


def test_figure_index_has_no_empty_playback_heading(tmp_path):
    from hzdwalk.viz.figures import write_index

    page = write_index(tmp_path, [tmp_path / "fig.png"], []).read_text()
    assert "Gait playbacks" not in page and "fig.png" in page


def test_a_reduced_table3_is_labelled_not_comparable():
    import json as json_module

    from hzdwalk.optim.table3 import format_table3

    summary = GAIT.parents[1] / "table3.json"
    rows = json_module.loads(summary.read_text())["rows"]
    full = format_table3(rows)
    assert full == (GAIT.parents[1] / "table3.md").read_text().strip()  # unchanged
    reduced = format_table3(rows, (0.6, 1.2, 1.8))
    assert reduced.startswith("Reduced run: means over 3 speeds (0.6, 1.2, 1.8 m/s)")
    assert "| -0.4 % |" in full and "-0.4 %" not in reduced


def test_an_optimization_result_prints_one_line_and_saves_itself(tmp_path):
    from hzdwalk.hzd import GaitCase, GaitEvaluator, ModelSettings
    from hzdwalk.optim.gait_optimizer import optimize_gait
    from hzdwalk.robot import load_biped

    result = optimize_gait(GaitEvaluator(load_biped("bauer2015"), ModelSettings(), 101), 1.0)
    text = repr(result)
    assert "\n" not in text and "c_T 0." in text and "alpha" not in text, text
    path = result.save(tmp_path / "g.json", steps=1)
    saved = GaitCase.from_file(path)
    assert abs(saved.evaluate().cost_of_transport - result.cost_of_transport) < 1e-3
    assert json.loads(path.read_text())["checks"]["optimizer"]["success"] == result.success


def test_a_description_without_swap_follows_the_naming_convention(tmp_path, capsys):
    """Without `swap` the legs swap by their index (was the identity: `info` OK, then
    optimize failed with "theta_plus - theta_minus = 5.55e-17")."""
    from hzdwalk.robot import load_biped

    toml = lambda t: "\n".join(l for l in t.splitlines() if not l.startswith("swap"))  # noqa: E731, E741
    path = _robot_variant(tmp_path, "walker", None, toml)
    assert load_biped(path).description.swap == load_biped("rabbit5").description.swap
    odd = _robot_variant(tmp_path, "odd", None, lambda t: toml(t).replace("knee_2", "knee_b"))
    (tmp_path / "odd.urdf").write_text(
        (tmp_path / "odd.urdf").read_text().replace("knee_2", "knee_b")
    )
    _expect_error(["info", odd], capsys, "swap")


def test_a_fresh_spring_run_reports_no_resumed_solves(tmp_path, capsys):
    """Solves repeated within a run (speed continuation) are not "from checkpoint"; only
    an earlier run's are, on --resume."""
    argv = ["springs", "--topology", "none", "--speeds", "0.8", "1.2", "--workers", "1",
            "--no-verify", "--out", str(tmp_path / "o")]  # fmt: skip
    assert main(argv) == 0
    first = capsys.readouterr().out
    assert "from an earlier run" not in first and "from checkpoint" not in first, first
    assert main([*argv, "--resume"]) == 0
    assert "from an earlier run" in capsys.readouterr().out


# ------------------------------------------------------------------ progress
def test_progress_in_a_log_is_throttled_with_totals(capsys):
    """Piped to a log: a line every `interval` seconds with the total expected and an
    estimate, every accepted center; nothing when quiet (was one line per solve)."""
    from hzdwalk.optim.spring_optimizer import ProgressReporter

    progress = ProgressReporter("lin-ll: inner solves", interval=60.0)
    progress.expect(100)
    for k in range(100):
        progress(f"lin-ll: solve {k + 1} done")
    progress("lin-ll: center [900.0] mean c_T 0.0512 mesh 1e-2")
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 2, lines
    assert lines[0].startswith("lin-ll: inner solves: 1 of 100 done")
    assert "100 of 100 done" in lines[1] and "center" in lines[1]
    quiet = ProgressReporter("x", quiet=True)
    quiet.expect(3)
    for _ in range(3):
        quiet("solve done")
    quiet("center [1] mean c_T 1")
    assert capsys.readouterr().err == ""


def test_debug_shows_the_traceback_and_keeps_the_exit_code(tmp_path, capsys):
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    assert main(["--debug", "evaluate", str(bad)]) == 2  # was 1 (the raised exception)
    err = capsys.readouterr().err
    assert "Traceback" in err and err.strip().splitlines()[-1].startswith("biped: error:")


def test_a_resume_with_a_coarser_tolmesh_keeps_the_better_result(tmp_path, capsys):
    """The finer search's result and gaits stay; the coarser one goes beside them (it used
    to replace a better result)."""
    argv = ["springs", "--topology", "lin-ll", "--beta", "k_ll=600", "--speeds", "0.8", "1.2",
            "--search", "pattern", "--mesh", "0.1", "--workers", "1", "--no-verify",
            "--out", str(tmp_path / "o")]  # fmt: skip
    assert main([*argv, "--tol-mesh", "0.001"]) == 0
    result = tmp_path / "o" / "springs_lin-ll.json"
    fine = json.loads(result.read_text())
    gaits = {p.name: p.read_bytes() for p in (tmp_path / "o" / "gaits").iterdir()}
    capsys.readouterr()
    # 0.09: it stops at the first failed poll (mesh 0.1 -> 0.05), short of the finer optimum
    assert main([*argv, "--tol-mesh", "0.09", "--resume"]) == 0
    coarse = json.loads((tmp_path / "o" / "springs_lin-ll.coarser.json").read_text())
    assert coarse["mean_cost_of_transport"] > fine["mean_cost_of_transport"]
    assert json.loads(result.read_text()) == fine
    assert {p.name: p.read_bytes() for p in (tmp_path / "o" / "gaits").iterdir()} == gaits
    assert "earlier result is better" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("mesh", "fragment"),
    [("missing_part.stl", "could not be found"), ("bad.stl", "Failed to determine STL")],
)
def test_mesh_failures_name_the_reason(mesh, fragment, tmp_path, capsys):
    """Not assimp's C++ source location ("From file: .../assimp.cpp")."""
    from hzdwalk.robot import bundled_urdf_path

    text = bundled_urdf_path("bauer2015").read_text()
    visual = f'<visual><geometry><mesh filename="{mesh}"/></geometry></visual>'
    text = text.replace('<link name="trunk">', '<link name="trunk">' + visual, 1)
    (tmp_path / "bad.stl").write_text("this is not a mesh")
    (tmp_path / "r.urdf").write_text(text)
    assert main(["show", str(tmp_path / "r.urdf"), "--html", str(tmp_path / "r.html")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and fragment in err and "From file" not in err, err


def test_a_5001_digit_integer_in_a_toml_is_one_line(tmp_path, capsys):
    digits = "9" * 5001
    config = tmp_path / "run.toml"
    config.write_text(f'topology = "none"\nmax_polls = {digits}\n')
    _expect_error(["springs", "--check", "--config", str(config)], capsys, "malformed TOML")
    path = _robot_variant(
        tmp_path,
        "walker",
        None,
        lambda t: t.replace("foot_clearance = 0.03", f"foot_clearance = {digits}"),
    )
    _expect_error(["info", path], capsys, "robot description", "5001 digits")
