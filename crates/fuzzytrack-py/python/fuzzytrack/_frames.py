"""pandas views of results (imported only when ``to_pandas()`` is called)."""

from __future__ import annotations

from typing import Any


def _pandas() -> Any:
    try:
        import pandas
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise ImportError(
            "to_pandas() needs pandas: pip install pandas (or pip install 'fuzzytrack[pandas]')"
        ) from e
    return pandas


def frame(columns: dict, order: list) -> Any:
    """A run's time series, columns in the order of the CLI's timeseries CSV."""
    return _pandas().DataFrame({name: columns[name] for name in order})


def measures(results: dict) -> Any:
    """results.json as one row per controller and joint, with the columns of results.csv."""
    rows = []
    for c in results["controllers"]:
        for j in c["joints"]:
            row = {"controller": c["name"], "joint": j["joint"], "outcome": c["outcome"]["status"]}
            row.update(j["error"])
            row["measured_rms_rad"] = j["measured_error"]["rms_rad"]
            row["measured_max_abs_rad"] = j["measured_error"]["max_abs_rad"]
            for k, v in j["command"].items():
                row["saturated_fraction" if k == "saturated_fraction" else f"command_{k}"] = v
            rows.append(row)
    return _pandas().DataFrame(rows)
