"""Bad input: a clear one-line error naming the value, exit code 2, no traceback, nothing lost."""

from __future__ import annotations

import errno
import json
import subprocess
import sys
from pathlib import Path

import pytest

from hzdwalk.biped.cli import main
from hzdwalk.hzd import GaitCase, ModelSettings, symmetric_gait, write_json_atomic
from hzdwalk.optim import executors
from hzdwalk.robot import bundled_urdf_path

BAUER = bundled_urdf_path("bauer2015").read_text()
RESULTS = Path(__file__).resolve().parents[1] / "results"


def _urdf(tmp_path, text, name="robot.urdf"):
    path = tmp_path / name
    path.write_bytes(text.encode("utf-8", "surrogateescape"))
    return str(path)


def _gait(tmp_path, biped, **changes):
    case = GaitCase("bauer2015", biped, symmetric_gait(biped), ModelSettings())
    path = case.save(tmp_path / "gait.json")
    data = json.loads(path.read_text())
    data.update(changes)
    path.write_text(json.dumps(data).replace('"__nan__"', "NaN"))
    return str(path)


def _expect_error(argv, capsys, *fragments):
    capsys.readouterr()  # what came before (a first build's notice) is not this command's
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("biped: error:") and "Traceback" not in err, err
    assert len(err.splitlines()) == 1, err
    for fragment in fragments:
        assert fragment in err, (fragment, err)


ROBOT_CASES = [
    ("missing", None, "no_such.urdf"),
    ("not xml", "garbage <<", "not readable XML"),
    ("not a robot", "<xml/>", "expected <robot>"),
    (
        "roll joint",
        BAUER.split('<joint name="hip_1"')[0]
        + '<joint name="hip_1"'
        + BAUER.split('<joint name="hip_1"')[1].replace('xyz="0 -1 0"', 'xyz="1 0 0"', 1),
        "hip_1",
    ),
    ("floating base", BAUER.replace('type="prismatic"', 'type="floating"', 1), "joint"),
    (
        "missing foot",
        BAUER.replace('link name="foot_2"', 'link name="toe_2"').replace(
            '<child link="foot_2"/>', '<child link="toe_2"/>'
        ),
        "foot_2",
    ),
    ("binary", "\udcff\udcfe<robot", "not readable XML"),
    (
        "zero-length leg",
        BAUER.replace(
            '<child link="foot_1"/>\n    <origin xyz="0 0 -0.892"',
            '<child link="foot_1"/>\n    <origin xyz="0 0 0"',
        ),
        "length 0 m",
    ),
    ("negative mass", BAUER.replace('<mass value="48.2"/>', '<mass value="-48.2"/>'), "mass"),
    ("zero mass", BAUER.replace('<mass value="48.2"/>', '<mass value="0"/>'), "mass of body"),
    ("zero inertia", BAUER.replace('iyy="3.09"', 'iyy="0"'), "iyy"),
    ("inf origin", BAUER.replace('xyz="0 0 0.289"', 'xyz="0 0 inf"', 1), "not finite"),
    ("nan inertia", BAUER.replace('ixx="3.09"', 'ixx="nan"'), "trunk"),
    ("text mass", BAUER.replace('<mass value="15.9"/>', '<mass value="heavy"/>', 1), "heavy"),
    (
        "closed loop",
        BAUER.replace(
            '<parent link="leg_2"/><child link="foot_2"/>',
            '<parent link="leg_1"/><child link="leg_2"/>',
        ),
        "URDF",
    ),
]


@pytest.mark.parametrize("label,text,fragment", ROBOT_CASES, ids=[c[0] for c in ROBOT_CASES])
def test_bad_urdf(label, text, fragment, tmp_path, capsys):
    path = str(tmp_path / "no_such.urdf") if text is None else _urdf(tmp_path, text)
    _expect_error(["info", path], capsys, fragment)


def test_unreadable_urdf(tmp_path, capsys):
    (tmp_path / "robot.urdf").mkdir()  # a directory where the file should be
    _expect_error(["info", str(tmp_path / "robot.urdf")], capsys, "robot.urdf")


def test_description_names_unknown_joints(tmp_path, capsys):
    urdf = bundled_urdf_path("rabbit5")
    (tmp_path / "rabbit5.urdf").write_text(urdf.read_text())
    toml = urdf.with_suffix(".toml").read_text().replace("knee_2", "ankle_2")
    (tmp_path / "rabbit5.toml").write_text(toml)
    _expect_error(["info", str(tmp_path / "rabbit5.urdf")], capsys, "unknown: ['ankle_2']")


#: Mutations of urdf/rabbit5.toml (line start -> replacement) and a fragment of the error.
DESCRIPTION_CASES = [
    ("theta a list", "theta = ", "theta = [1.0, 2.0]", "'theta'"),
    ("theta not a number", "theta = ", "theta = { base_pitch = true }", "base_pitch"),
    ("limit one number", "joint_limits = ", "joint_limits = { knee_1 = 1.0 }", "[lower, upper]"),
    ("limit a string", "joint_limits = ", 'joint_limits = { knee_1 = [0.0, "a"] }', "knee_1"),
    ("swap of numbers", "swap = ", "swap = [1, 2]", "swap pair"),
    ("clearance a string", "foot_clearance = ", 'foot_clearance = "high"', "foot_clearance"),
    ("clearance nan", "foot_clearance = ", "foot_clearance = nan", "foot_clearance"),
    ("one foot", "feet = ", 'feet = ["foot_1"]', "list of 2"),
    ("feet a string", "feet = ", 'feet = "foot_1"', "'feet'"),
    ("couplings a number", "couplings = ", "couplings = 5", "coupling kinds"),
    ("hips numbers", "hips = ", "hips = [1, 2]", "'hips'"),
    ("base joint boolean", "base_joints = ", "base_joints = [true]", "base_joints"),
]


def _rabbit_variant(tmp_path, line_start, replacement):
    """rabbit5 with one line of its description replaced; the URDF path."""
    urdf = bundled_urdf_path("rabbit5")
    (tmp_path / "rabbit5.urdf").write_text(urdf.read_text())
    lines = urdf.with_suffix(".toml").read_text().splitlines()
    changed = [replacement if line.startswith(line_start) else line for line in lines]
    assert changed != lines, line_start
    (tmp_path / "rabbit5.toml").write_text("\n".join(changed) + "\n")
    return str(tmp_path / "rabbit5.urdf")


@pytest.mark.parametrize(
    "label,start,replacement,fragment", DESCRIPTION_CASES, ids=[c[0] for c in DESCRIPTION_CASES]
)
def test_bad_description_types(label, start, replacement, fragment, tmp_path, capsys):
    _expect_error(["info", _rabbit_variant(tmp_path, start, replacement)], capsys, fragment)


@pytest.mark.parametrize("element", ["joint", "link"])
def test_duplicate_names_say_which(element, tmp_path, capsys):
    name = {"joint": "hip_2", "link": "leg_2"}[element]
    first = {"joint": "hip_1", "link": "leg_1"}[element]
    assert f'<{element} name="{name}"' in BAUER
    text = BAUER.replace(f'<{element} name="{name}"', f'<{element} name="{first}"')
    _expect_error(["info", _urdf(tmp_path, text)], capsys, f"{element} '{first}' is not unique")


GAIT_CASES = [
    ("wrong version", {"version": 99}, "version"),
    ("alpha shape", {"alpha": [[0.1, 0.2, 0.3]]}, "alpha"),
    ("nan theta", {"theta_minus": "__nan__"}, "theta_minus"),
    ("theta wrong side", {"theta_minus": 0.2}, "wrong side"),
    ("inf alpha", {"alpha": [[0.1, 0.2, 0.3, 1e400]] * 2}, "infinite"),
    ("unknown coupling", {"couplings": [{"kind": "elbow", "k": 1.0}]}, "elbow"),
    ("negative stiffness", {"couplings": [{"kind": "leg_leg", "k": -3.0}]}, "-3"),
    ("zero exponent", {"couplings": [{"kind": "leg_leg", "k": 3.0, "nu": 0.0}]}, "nu"),
    ("unknown robot", {"robot": "walker9000"}, "walker9000"),
    ("bad friction", {"mu0": -0.5}, "mu0"),
    ("stiffness a boolean", {"couplings": [{"kind": "leg_leg", "k_plus": True}]}, "k_plus"),
    ("coupling typo", {"couplings": [{"kind": "leg_leg", "k_pluss": 3.0}]}, "k_pluss"),
    ("alpha too long", {"alpha": [[0.1] * 200_000] * 2}, "n_alpha <= 30"),
    ("degree 2000", {"alpha": [[0.1] * 2001] * 2}, "n_alpha <= 30"),
    ("n_theta huge", {"n_theta": 10**9}, "3..10001"),
    ("n_theta boolean", {"n_theta": True}, "n_theta"),
]


@pytest.mark.parametrize("label,changes,fragment", GAIT_CASES, ids=[c[0] for c in GAIT_CASES])
def test_bad_gait_file(label, changes, fragment, tmp_path, biped, capsys):
    _expect_error(["evaluate", _gait(tmp_path, biped, **changes)], capsys, fragment)


def test_gait_file_not_json(tmp_path, capsys):
    path = tmp_path / "gait.json"
    path.write_text("{ nope")
    _expect_error(["simulate", str(path)], capsys, "not JSON")


CONFIG_CASES = [
    ("unknown key", "speds = [1.0]\n", "did you mean 'speeds'"),
    ("speed <= 0", "speeds = [0.0, 1.0]\n", "speed"),
    ("empty speeds", "speeds = []\n", "at least one"),
    ("speed unreachable", "speeds = [1.0, 3.5]\n", "not reachable by walking"),
    ("tol_mesh <= 0", "tol_mesh = 0.0\n", "tol_mesh"),
    ("malformed", "speeds = [1.0,\n", "malformed TOML"),
    ("unknown topology", 'topology = "spring"\n', "topology"),
    ("out a number", "out = 5\n", "invalid out = 5: a string"),
    ("max_polls a string", 'max_polls = "many"\n', "invalid max_polls = 'many': an integer"),
    ("scheduler a number", "scheduler = 5\n", "invalid scheduler = 5: a string"),
    ("robot a list", 'robot = ["bauer2015"]\n', "invalid robot"),
    ("seed a string", '[optimizer]\nseed = "x"\n', "optimizer.seed"),
    ("multistart a float", "[optimizer]\nmultistart = 1.5\n", "optimizer.multistart"),
    ("workers a boolean", "workers = true\n", "invalid workers = True: an integer"),
    ("resume a string", 'resume = "no"\n', "invalid resume = 'no': true or false"),
    ("damping a boolean", "damping = true\n", "invalid damping = True: allowed is a finite"),
    ("beta a boolean", 'topology = "lin-ll"\n[beta]\nk_ll = true\n', "beta.k_ll = True"),
    ("n_theta huge", "n_theta = 1000000000\n", "invalid n_theta = 1000000000: an integer in 11"),
    ("degree huge", "degree = 2000\n", "invalid degree = 2000: an integer in 3..30"),
]


@pytest.mark.parametrize("label,text,fragment", CONFIG_CASES, ids=[c[0] for c in CONFIG_CASES])
def test_bad_config(label, text, fragment, tmp_path, capsys):
    config = tmp_path / "run.toml"
    config.write_text(text)
    _expect_error(
        ["springs", "--config", str(config), "--out", str(tmp_path / "o")], capsys, fragment
    )


def test_config_not_utf8(tmp_path, capsys):
    config = tmp_path / "run.toml"
    config.write_bytes(b'robot = "bauer\xff2015"\n')
    _expect_error(
        ["springs", "--config", str(config), "--out", str(tmp_path / "o")], capsys, "not UTF-8"
    )


def test_optimize_unreachable_speed_writes_nothing(tmp_path, capsys):
    out = tmp_path / "gait.json"
    _expect_error(["optimize", "--speed", "4.9", "--out", str(out)], capsys, "4.9", "sqrt(g l)")
    assert not out.exists()


def test_unreachable_scheduler(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(executors, "CONNECT_TIMEOUT", 2.0)
    argv = [
        "springs",
        "--topology",
        "none",
        "--speeds",
        "1.0",
        "--scheduler",
        "tcp://127.0.0.1:9",
        "--out",
        str(tmp_path / "o"),
    ]
    _expect_error(argv, capsys, "no Dask scheduler", "tcp://127.0.0.1:9")


def test_output_directory_not_writable(tmp_path, biped, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    _expect_error(["demo", "--out", str(blocker / "sub")], capsys, "cannot create its folder")


def test_disk_full_keeps_the_previous_result(tmp_path, monkeypatch):
    target = tmp_path / "result.json"
    write_json_atomic(target, {"version": 1})

    def full(*_args, **_kwargs):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(json, "dump", full)
    with pytest.raises(OSError, match="No space"):
        write_json_atomic(target, {"version": 2})
    assert json.loads(target.read_text()) == {"version": 1}
    assert [p.name for p in tmp_path.iterdir()] == ["result.json"]  # no temporary left


def test_output_that_is_not_a_regular_file_is_refused_before_any_work(tmp_path, capsys):
    import os
    import time

    fifo = tmp_path / "pipe.json"
    os.mkfifo(fifo)
    start = time.perf_counter()
    _expect_error(["optimize", "--speed", "1.0", "--out", str(fifo)], capsys, "pipe.json")
    assert time.perf_counter() - start < 5.0, "refused before the optimization"
    assert fifo.is_fifo(), "the FIFO is left as it was"
    folder = tmp_path / "a_folder"
    folder.mkdir()
    _expect_error(["optimize", "--speed", "1.0", "--out", str(folder)], capsys, "a folder")


def test_failed_optimization_never_replaces_a_result(tmp_path, capsys):
    good = tmp_path / "good.json"
    good.write_text('{"a": "good result"}\n')
    config = tmp_path / "run.toml"
    config.write_text("n_theta = 101\n[optimizer]\nmax_iterations = 1\nsearch_n_theta = 0\n")
    code = main(["optimize", "--config", str(config), "--speed", "1.0", "--out", str(good)])
    assert code == 1
    assert good.read_text() == '{"a": "good result"}\n', "the good file is untouched"
    failed = json.loads((tmp_path / "good.failed.json").read_text())
    assert failed["checks"]["optimizer"]["success"] is False
    assert "good.failed.json" in capsys.readouterr().out


@pytest.mark.parametrize(
    ("argv", "fragment"),
    [
        (["simulate", "g.json", "--kp", "nan"], "--kp: 'nan' is not a finite number > 0"),
        (["simulate", "g.json", "--steps", "-3"], "--steps: -3 is not in [1, 200]"),
        (["replay", "g.json", "--steps", "0"], "--steps: 0 is not in [1, 200]"),
        (["replay", "g.json", "--steps", "1000000"], "is not in [1, 200]"),
    ],
)
def test_numeric_options_are_bounded(argv, fragment, capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(argv)
    assert exit_info.value.code == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and err.startswith("biped: error:"), err
    assert fragment in err, err


def test_one_run_per_output_folder(tmp_path, capsys):
    from hzdwalk.optim.run_lock import run_lock

    folder = tmp_path / "run"
    argv = ["springs", "--topology", "none", "--speeds", "0.8", "--out", str(folder)]
    with run_lock(folder):  # another run is writing here
        _expect_error([*argv, "--no-verify"], capsys, "in use by another run", str(folder))
    assert not (folder / "springs_none.json").exists()
    # the lock of a finished (or killed) run is gone with its process: a new run proceeds
    with run_lock(folder):
        pass


def test_lock_of_a_killed_run_does_not_block(tmp_path):
    import signal
    import subprocess
    import sys

    from hzdwalk.optim.run_lock import run_lock

    holder = subprocess.Popen(
        [
            sys.executable,
            "-c",
            "import sys, time\nfrom optim.run_lock import run_lock\n"
            f"with run_lock({str(tmp_path)!r}):\n    print('locked', flush=True)\n"
            "    time.sleep(60)\n",
        ],
        stdout=subprocess.PIPE,
        text=True,
    )
    try:
        assert holder.stdout is not None and holder.stdout.readline().strip() == "locked"
        from hzdwalk.optim.exceptions import RunLockedError

        with pytest.raises(RunLockedError, match=str(holder.pid)), run_lock(tmp_path):
            pass
        holder.send_signal(signal.SIGKILL)
        holder.wait(timeout=10)
        with run_lock(tmp_path):  # the dead run's lock is released
            pass
    finally:
        holder.kill()


def test_silent_scheduler_fails_instead_of_hanging(tmp_path, capsys, monkeypatch):
    import socket
    import threading
    import time

    server = socket.socket()
    server.bind(("127.0.0.1", 0))
    server.listen(4)
    accepted = []
    threading.Thread(
        target=lambda: accepted.extend(server.accept() for _ in range(4)), daemon=True
    ).start()
    address = f"tcp://127.0.0.1:{server.getsockname()[1]}"
    argv = ["springs", "--topology", "none", "--speeds", "1.0", "--scheduler", address]
    monkeypatch.setattr(executors, "CONNECT_TIMEOUT", 2.0)
    start = time.perf_counter()
    _expect_error([*argv, "--out", str(tmp_path / "o")], capsys, "did not answer", address)
    assert time.perf_counter() - start < 2.0 + 5.0  # the timeout, the helper's 2 s, a margin
    server.close()


def test_show_configuration_of_the_wrong_length(tmp_path, capsys):
    argv = ["show", "bauer2015", "--q", "1", "2", "--html", str(tmp_path / "s.html")]
    _expect_error(argv, capsys, "5 finite values", "base_x (1)", "hip_2 (1)")
    assert not (tmp_path / "s.html").exists()


@pytest.mark.parametrize(
    "command,package",
    [("replay", "meshcat"), ("show", "meshcat"), ("figures", "matplotlib")],
)
def test_missing_extra_is_one_line(command, package, tmp_path, biped, monkeypatch, capsys):
    for module in ("meshcat", "matplotlib"):  # the core install: no viz extra
        monkeypatch.setitem(sys.modules, module, None)
    target = {
        "replay": [_gait(tmp_path, biped), "--html", str(tmp_path / "r.html")],
        "show": ["bauer2015", "--html", str(tmp_path / "s.html")],
        "figures": [str(RESULTS / "table3"), "--out", str(tmp_path / "figs")],
    }[command]
    _expect_error([command, *target], capsys, f"'{package}'", "pip install 'hzdwalk[viz]'")


def test_closed_output_pipe_is_quiet(tmp_path, biped):
    """`biped evaluate G | head -2`: the reader leaves; no error message, exit 141."""
    gait = _gait(tmp_path, biped)
    command = [sys.executable, "-m", "hzdwalk.biped", "evaluate", gait]
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    assert process.stdout is not None and process.stderr is not None
    process.stdout.close()  # before the program writes its first line
    err = process.stderr.read().decode()
    assert process.wait(timeout=120) == 141, err
    assert err == "", err


def test_stalled_workers_end_in_an_error_not_a_hang():
    """A worker (or scheduler) that stops answering: StalledRunError after the timeout."""
    import concurrent.futures as cf
    import threading
    import time

    from hzdwalk.optim.exceptions import StalledRunError
    from hzdwalk.optim.executors import as_completed

    release = threading.Event()
    with cf.ThreadPoolExecutor(2) as pool:
        quick = pool.submit(lambda: 1)
        stuck = pool.submit(release.wait, 30.0)
        start = time.perf_counter()
        finished = []
        with pytest.raises(StalledRunError, match="1 pending"):
            for future in as_completed([quick, stuck], stall_timeout=0.3):
                finished.append(future)
        assert finished == [quick], "the finished solve is delivered before the error"
        assert time.perf_counter() - start < 5.0
        release.set()
