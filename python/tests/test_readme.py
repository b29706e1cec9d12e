"""The fmpy examples of README.md and docs/FMU.md: they run as printed and print what they show."""

from __future__ import annotations

import contextlib
import io
import re
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
README = REPO / "README.md"
FMU_PAGE = REPO / "docs" / "FMU.md"


def readme_blocks(language: str, page: Path = README) -> list[str]:
    text = page.read_text(encoding="utf-8")
    return re.findall(rf"```{language}\n(.*?)```", text, flags=re.DOTALL)


def test_readme_fmpy_example_prints_what_the_readme_shows(fmu_file) -> None:
    snippet = readme_blocks("python")[0]
    shown = readme_blocks("text")[0]
    assert '"target/fmu/WmrTracking.fmu"' in snippet
    snippet = snippet.replace('"target/fmu/WmrTracking.fmu"', repr(str(fmu_file)))
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(snippet, "README.md", "exec"), {})
    assert out.getvalue() == shown


def test_readme_example_is_a_run_that_settles_within_the_limits() -> None:
    shown = readme_blocks("text")[0]
    match = re.search(r"settled: (\w+), settling time ([\d.]+) s", shown)
    assert match, shown
    assert match.group(1) == "True"
    assert float(match.group(2)) < 80.0
    peaks = re.search(
        r"peak torques ([\d.]+) / ([\d.]+) N·m, torque limits \(2 N·m\) kept: (\w+)", shown
    )
    assert peaks, shown
    assert max(float(peaks.group(1)), float(peaks.group(2))) <= 2.0
    assert peaks.group(3) == "True"


def test_readme_ssp_example_runs_the_spiral_scenario(fmu_file) -> None:
    """The SSP example selects a scenario's parameter set: the run follows the spiral's
    reference speed vd = 0.2 + 0.001·t (the circle's stays 0.2)."""
    (snippet,) = [b for b in readme_blocks("python", FMU_PAGE) if "read_ssv" in b]
    ssp = fmu_file.parent / "WmrTracking.ssp"
    assert snippet.count('"target/fmu/WmrTracking.ssp"') == 2
    snippet = snippet.replace('"target/fmu/WmrTracking.ssp"', repr(str(ssp)))
    namespace: dict = {}
    exec(compile(snippet, "docs/FMU.md", "exec"), namespace)
    end = namespace["result"][-1]
    assert end["time"] > 79.9
    assert abs(end["controller.vd"] - (0.2 + 0.001 * 80.0)) < 1e-9


def test_readme_table_example_prints_what_the_readme_shows(fmu_file) -> None:
    """The "Your own path" example: the warehouse table through fmpy ends where it shows."""
    (snippet,) = [b for b in readme_blocks("python") if "reference.table" in b]
    (shown,) = [b for b in readme_blocks("text") if b.startswith("reference at")]
    assert '"target/fmu/WmrTracking.fmu"' in snippet
    assert '"tuner/paths/warehouse.csv"' in snippet
    snippet = snippet.replace('"target/fmu/WmrTracking.fmu"', repr(str(fmu_file)))
    snippet = snippet.replace(
        '"tuner/paths/warehouse.csv"', repr(str(REPO / "tuner" / "paths" / "warehouse.csv"))
    )
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(snippet, "README.md", "exec"), {})
    assert out.getvalue() == shown
