"""A tabulated reference (`reference.source = table`) through fmpy, against SciPy.

The FMU's `vd`, `wd` at every internal sample of a 100 s run (10 001 points) match SciPy's
`PchipInterpolator` (a table without slope columns) and `CubicHermiteSpline` (with them) to
1e-12 of the signal's largest sample. The derivatives `vd_dot`, `wd_dot` are no outputs: the
shared vector file `tests/data/table_scipy.txt` holds SciPy's values and derivatives at 257
points of both tables, which the Rust unit test `table::tests::scipys_vectors_are_matched`
compares with the model's, and which this file checks is what SciPy computes.
"""

from __future__ import annotations

import os
from pathlib import Path

import fmpy
import numpy as np
import pytest
from conftest import REPO_ROOT, fmu_file_path
from scipy.interpolate import CubicHermiteSpline, PchipInterpolator

FMU_DIR = fmu_file_path().parent
VECTORS = REPO_ROOT / "tests" / "data" / "table_scipy.txt"
STOP = 100.0
STEP = 0.01
#: |model − SciPy| ≤ TOLERANCE · (the signal's largest |sample|).
TOLERANCE = 1e-12


def _samples(seed: int, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """n uneven times over [0, STOP] and two signals that rise, fall and turn."""
    rng = np.random.default_rng(seed)
    gaps = rng.uniform(0.3, 1.0, n - 1)
    t = np.concatenate([[0.0], np.cumsum(gaps) * STOP / gaps.sum()])
    t[-1] = STOP
    vd = 0.25 + 0.1 * np.sin(t / 7.0) + rng.uniform(-0.03, 0.03, n)
    wd = 0.3 * np.sin(t / 11.0) + rng.uniform(-0.05, 0.05, n)
    return t, vd, wd


def _tables() -> dict[str, tuple[str, list, np.ndarray]]:
    """name → (the table's text, the two SciPy interpolants, the samples' largest |value|s)."""
    t, vd, wd = _samples(24, 60)
    pchip = [PchipInterpolator(t, vd), PchipInterpolator(t, wd)]
    text = "t,vd,wd\n" + "".join(
        ",".join(repr(float(x)) for x in row) + "\n" for row in zip(t, vd, wd)
    )
    t2, vd2, wd2 = _samples(25, 45)
    slopes = np.random.default_rng(26).uniform(-0.05, 0.05, (2, t2.size))
    hermite = [CubicHermiteSpline(t2, vd2, slopes[0]), CubicHermiteSpline(t2, wd2, slopes[1])]
    rows = zip(t2, vd2, wd2, slopes[0], slopes[1])
    text2 = "# t vd wd vd_dot wd_dot\n" + "".join(
        "\t".join(repr(float(x)) for x in row) + "\n" for row in rows
    )
    scale = np.array([np.abs(vd).max(), np.abs(wd).max()])
    scale2 = np.array([np.abs(vd2).max(), np.abs(wd2).max()])
    return {"pchip": (text, pchip, scale), "hermite": (text2, hermite, scale2)}


TABLES = _tables()


def _vectors() -> str:
    """The shared vector file's text: each table, then SciPy at 257 points of [0, STOP]."""
    points = np.linspace(0.0, STOP, 257)
    out = [
        "# SciPy's PchipInterpolator and CubicHermiteSpline on two reference tables: the\n",
        "# values and derivatives the model must match. Written by python/tests/test_table.py\n",
        "# (WMR_WRITE_VECTORS=1); read by src/model/table.rs's tests.\n",
    ]
    for name, (text, (v, w), _) in TABLES.items():
        out.append(f"## table {name}\n{text}## scipy {name}: t vd wd vd_dot wd_dot\n")
        dv, dw = v.derivative(), w.derivative()
        for x in points:
            values = (x, v(x), w(x), dv(x), dw(x))
            out.append(" ".join(repr(float(y)) for y in values) + "\n")
    return "".join(out)


def test_the_shared_vectors_are_scipys() -> None:
    expected = _vectors()
    if os.environ.get("WMR_WRITE_VECTORS") == "1":
        VECTORS.parent.mkdir(parents=True, exist_ok=True)
        VECTORS.write_text(expected)
    assert VECTORS.read_text() == expected, (
        f"{VECTORS} is not what SciPy computes now: rerun with WMR_WRITE_VECTORS=1"
    )


def _run(path: Path, text: str) -> np.ndarray:
    return fmpy.simulate_fmu(
        str(path),
        stop_time=STOP,
        step_size=STEP,
        output_interval=STEP,
        start_values={"reference.source": 3, "reference.table": text},
        output=["vd", "wd"],
    )


@pytest.mark.parametrize(
    ("name", "fmu"),
    [
        ("pchip", "WmrTracking.fmu"),
        ("hermite", "WmrTracking.fmu"),
        ("pchip", "fmi3/WmrController.fmu"),
    ],
)
def test_the_fmus_reference_is_scipys_interpolation(name: str, fmu: str) -> None:
    path = FMU_DIR / fmu
    if not path.is_file():
        pytest.fail(f"{path} not found: run `cargo xtask bundle`", pytrace=False)
    text, (v, w), scale = TABLES[name]
    result = _run(path, text)
    # The FMU's sample j is at j·STEP exactly, as these times are.
    t = np.arange(result.size) * STEP
    assert result.size == 10_001
    assert np.array_equal(result["time"], t) or np.allclose(result["time"], t, rtol=0, atol=1e-9)
    for signal, spline, s in (("vd", v, scale[0]), ("wd", w, scale[1])):
        error = np.abs(result[signal] - spline(t)).max() / s
        assert error <= TOLERANCE, f"{name} {signal} in {fmu}: {error:.3e}"
