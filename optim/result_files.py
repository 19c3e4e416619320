"""Result files read back (a spring search's ``springs_<topology>.json``): checked before use.

``biped table3`` reads the rows that earlier runs finished, and ``biped figures`` every result
in a folder; a file that was cut short, edited or replaced by something else is refused with
one line naming it and what is wrong, instead of failing deep inside with a traceback.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

from hzdwalk.hzd.argument_checks import is_number
from hzdwalk.optim.exceptions import ConfigError
from hzdwalk.optim.inner_solve import invalid_solve_record
from hzdwalk.robot.input_file import read_input_text


def _problem(data: Any) -> str:
    """What is wrong with a spring result's content ('' when nothing)."""
    if not isinstance(data, dict):
        return "not a JSON object"
    if not isinstance(data.get("topology"), str) or not isinstance(data.get("beta"), dict):
        return "no topology or beta"
    mean = data.get("mean_cost_of_transport")
    if mean is not None and not (is_number(mean) and not math.isnan(mean)):
        return f"mean_cost_of_transport {mean!r}"
    speeds = data.get("speeds")
    if not isinstance(speeds, list):
        return "no list of speeds"
    for index, record in enumerate(speeds):
        problem = invalid_solve_record(record)
        if problem:
            return f"speeds[{index}]: {problem}"
    return ""


def _read_json(path: str | Path, key: str, what: str) -> Any:
    """The JSON content of ``path`` (bounded read), or a ConfigError naming ``what``."""
    try:
        return json.loads(read_input_text(path))
    except OSError as error:
        raise ConfigError(key, str(path), f"readable ({error.strerror})") from None
    except (ValueError, RecursionError) as error:  # not JSON, not UTF-8, nested too deeply
        reason = str(error).splitlines()[0] if str(error) else type(error).__name__
        raise ConfigError(key, str(path), f"a JSON {what} ({reason})") from None


def read_spring_result(path: str | Path) -> dict[str, Any]:
    """The content of a spring result file, checked.

    Raises:
        ConfigError: Unreadable, not JSON, or not a spring result.
    """
    data = _read_json(path, "result file", "spring result")
    problem = _problem(data)
    if problem:
        raise ConfigError("result file", str(path), f"a spring result ({problem})")
    return data


def read_table3_summary(path: str | Path) -> dict[str, Any]:
    """The content of a ``table3.json`` summary, checked (its rows' fields).

    Raises:
        ConfigError: Unreadable, not JSON, or not a Table 3 summary.
    """
    data = _read_json(path, "summary", "Table 3 summary")
    rows = data.get("rows") if isinstance(data, dict) else None

    def valid(row: Any) -> bool:
        names = ("topology", "label")
        means = ("mean_cost_of_transport", "paper_mean_cost_of_transport")
        return (
            isinstance(row, dict)
            and all(isinstance(row.get(k), str) for k in names)
            and all(row.get(k) is None or is_number(row[k]) for k in means)
        )

    if not isinstance(rows, list) or not all(valid(r) for r in rows):
        raise ConfigError("summary", str(path), "a Table 3 summary (a list of rows)")
    return data
