"""WmrTracking.ssp against the SSP 1.0 standard and its scenario variants.

Every SSD and SSV in the archive passes the SSP 1.0 XML schemas (the ones fmpy ships, read
with lxml); the archive holds the default `SystemStructure.ssd` and one variant per scenario,
each binding its own parameter set at system level only; OMSimulator's annotation names a
fixed-step master at the FMUs' step; and the parameters each variant binds, applied by a
feedthrough-respecting master, reproduce WmrTracking.fmu's run of that scenario bit for bit.
"""

from __future__ import annotations

import re
import zipfile
from collections.abc import Iterator, Mapping
from pathlib import Path

import fmpy.ssp
import numpy as np
import pytest
from fmpy.ssp.ssd import read_ssv
from lxml import etree
from test_split_fmus import (
    CONTROLLER_SIGNALS,
    FMU_DIR,
    STATE,
    STEP,
    STEPS,
    _open,
    _start,
    monolithic,
)

from wmr_fmu.fmu import WmrFmu
from wmr_fmu.scenarios import SCENARIOS
from wmr_fmu.tuner import scenario_parameters

SSP = FMU_DIR / "WmrTracking.ssp"
SCHEMAS = Path(fmpy.ssp.__file__).parent / "schema"
NS = {
    "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
    "oms": "https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd",
}
#: Each system structure in the archive and the scenario it selects.
VARIANTS = {"SystemStructure.ssd": "circle", **{f"{name}.ssd": name for name in SCENARIOS}}


@pytest.fixture(scope="module")
def fmus() -> Iterator[dict[str, WmrFmu]]:
    opened = {name: _open(name) for name in ("WmrTracking", "WmrController", "WmrPlant")}
    yield opened
    for fmu in opened.values():
        fmu.close()


@pytest.fixture(scope="module")
def archive() -> dict[str, bytes]:
    if not SSP.is_file():
        pytest.fail(f"{SSP} not found: run `cargo xtask bundle`", pytrace=False)
    with zipfile.ZipFile(SSP) as ssp:
        return {name: ssp.read(name) for name in ssp.namelist()}


def _schema(name: str) -> etree.XMLSchema:
    return etree.XMLSchema(etree.parse(str(SCHEMAS / name)))


def test_the_archive_holds_one_system_structure_per_scenario(archive: dict[str, bytes]) -> None:
    at_root = sorted(n for n in archive if "/" not in n)
    assert at_root == sorted(VARIANTS)
    assert sorted(n for n in archive if n.endswith(".ssv")) == sorted(
        f"resources/{name}.ssv" for name in SCENARIOS
    )
    names = [etree.fromstring(archive[n]).get("name") for n in VARIANTS]
    assert len(set(names)) == len(names), f"SSP 1.0 wants distinct variant names: {names}"


def test_every_ssd_and_ssv_passes_the_ssp_1_0_schema(archive: dict[str, bytes]) -> None:
    schemas = {
        ".ssd": _schema("SystemStructureDescription.xsd"),
        ".ssv": _schema("SystemStructureParameterValues.xsd"),
    }
    checked = []
    for name, data in archive.items():
        suffix = Path(name).suffix
        if suffix in schemas:
            schemas[suffix].assertValid(etree.fromstring(data))
            checked.append(name)
    assert len(checked) == len(VARIANTS) + len(SCENARIOS)
    # The check has teeth: an element SSP 1.0 does not define fails it.
    broken = etree.fromstring(archive["SystemStructure.ssd"])
    broken.find("ssd:System", NS).insert(0, etree.Element(f"{{{NS['ssd']}}}Bogus"))
    assert not schemas[".ssd"].validate(broken)


def _binding(archive: dict[str, bytes], ssd: str) -> str:
    """The one parameter source the variant binds; nothing is bound anywhere else."""
    root = etree.fromstring(archive[ssd])
    system = root.find("ssd:System", NS)
    bindings = system.findall("ssd:ParameterBindings/ssd:ParameterBinding", NS)
    assert len(bindings) == 1, ssd
    assert root.findall(".//ssd:Component/ssd:ParameterBindings", NS) == [], ssd
    assert root.findall(".//ssd:ParameterValues", NS) == [], ssd
    assert bindings[0].get("prefix") is None
    return bindings[0].get("source")


@pytest.mark.parametrize("ssd", list(VARIANTS))
def test_each_variant_binds_its_scenario_at_system_level_only(
    archive: dict[str, bytes], ssd: str
) -> None:
    source = _binding(archive, ssd)
    assert source == f"resources/{VARIANTS[ssd]}.ssv"
    assert source in archive


@pytest.mark.parametrize("ssd", list(VARIANTS))
def test_omsimulator_finds_a_fixed_step_master_at_the_fmus_step(
    archive: dict[str, bytes], fmus: dict[str, WmrFmu], ssd: str
) -> None:
    system = etree.fromstring(archive[ssd]).find("ssd:System", NS)
    # OMSimulator reads the first annotation of the system, by these qualified names.
    first = system.find("ssd:Annotations", NS)[0]
    assert first.tag == f"{{{NS['ssc']}}}Annotation"
    assert first.get("type") == "org.openmodelica"
    assert first.prefix == "ssc" and first[0].prefix == "oms"
    master = first.find("oms:Annotations/oms:SimulationInformation/oms:FixedStepMaster", NS)
    assert master is not None and master.get("description") == "oms-ma"
    step = fmus["WmrController"].start_value("step_size")
    assert float(master.get("stepSize")) == step == STEP


def _bound_parameters(archive: dict[str, bytes], ssd: str) -> dict[str, dict[str, float]]:
    """What the variant's binding gives each element, by the hierarchical names
    `<element>.<variable>` SSP 1.0 defines for a system-level binding."""
    values = etree.fromstring(archive[_binding(archive, ssd)])
    bound: dict[str, dict[str, float]] = {"controller": {}, "plant": {}}
    for p in values.findall("ssv:Parameters/ssv:Parameter", NS):
        element, _, variable = p.get("name").partition(".")
        bound[element][variable] = float(p.find("ssv:Real", NS).get("value"))
    return bound


def _split_run(fmus: Mapping[str, WmrFmu], bound: Mapping[str, Mapping[str, float]]) -> np.ndarray:
    """The feedthrough-respecting master on the split FMUs, each parametrised only by what
    is bound to it; the rows of `monolithic`."""
    controller, plant = fmus["WmrController"], fmus["WmrPlant"]
    for element, fmu in (("controller", controller), ("plant", plant)):
        assert set(bound[element]) <= set(fmu.variables), f"{element} lacks some bound name"
    c = _start(controller, bound["controller"], "controller")
    p = _start(plant, bound["plant"], "plant")
    c_state = [controller.vr(n) for n in STATE]
    c_torques = [controller.vr(n) for n in ("tau1", "tau2")]
    c_signals = [controller.vr(n) for n in CONTROLLER_SIGNALS]
    p_state = [plant.vr(n) for n in STATE]
    p_torques = [plant.vr(n) for n in ("tau1", "tau2")]

    def exchange() -> list[float]:
        state = p.getReal(p_state)
        c.setReal(c_state, state)
        p.setReal(p_torques, c.getReal(c_torques))
        return [*state, *c.getReal(c_signals)]

    # As an importer may: the plant's initial outputs read in Initialization Mode.
    first = exchange()
    p.exitInitializationMode()
    c.exitInitializationMode()
    assert exchange() == first
    rows = [first]
    for j in range(STEPS):
        for slave in (c, p):
            slave.doStep(currentCommunicationPoint=j * STEP, communicationStepSize=STEP)
        rows.append(exchange())
    for slave in (c, p):
        slave.terminate()
        slave.freeInstance()
    return np.array(rows)


@pytest.mark.parametrize("ssd", list(VARIANTS))
def test_each_variant_selects_its_scenario_bit_for_bit(
    archive: dict[str, bytes], fmus: dict[str, WmrFmu], ssd: str
) -> None:
    scenario = VARIANTS[ssd]
    bound = _bound_parameters(archive, ssd)
    for key, value in SCENARIOS[scenario].parameters().items():
        assert bound["controller"][key] == value, key
    got = _split_run(fmus, bound)
    expected = monolithic(fmus, scenario_parameters(SCENARIOS[scenario]))
    assert got.shape == expected.shape
    differ = np.flatnonzero((got.view(np.uint64) != expected.view(np.uint64)).any(axis=0))
    names = STATE + CONTROLLER_SIGNALS
    assert differ.size == 0, f"{ssd} differs from {scenario}: {[names[i] for i in differ]}"
    other = "spiral" if scenario == "circle" else "circle"
    elsewhere = monolithic(fmus, scenario_parameters(SCENARIOS[other]))
    assert not np.array_equal(got, elsewhere), "the scenarios' runs differ"


#: The `.ssv` parameters README.md shows for a table reference.
README = Path(__file__).resolve().parents[2] / "README.md"


def _readme_ssv_parameters() -> bytes:
    (block,) = re.findall(r"```xml\n(.*?)```", README.read_text(encoding="utf-8"), re.DOTALL)
    return (
        f'<?xml version="1.0" encoding="UTF-8"?>\n<ssv:ParameterSet version="1.0" name="table" '
        f'xmlns:ssv="{NS["ssv"]}"><ssv:Parameters>{block}</ssv:Parameters></ssv:ParameterSet>'
    ).encode()


def test_an_ssv_sets_a_table_reference_as_a_string(tmp_path: Path, fmus: dict[str, WmrFmu]) -> None:
    """README's `.ssv` parameters (`reference.table` as an `ssv:String`) pass the SSV 1.0
    schema, fmpy's `read_ssv` reads the text back with its line breaks, and the split FMUs
    they parametrise run the table bit for bit as WmrTracking does."""
    data = _readme_ssv_parameters()
    _schema("SystemStructureParameterValues.xsd").assertValid(etree.fromstring(data))
    path = tmp_path / "table.ssv"
    path.write_bytes(data)
    read = {p.name: p for p in read_ssv(str(path)).parameters}
    table = read["controller.reference.table"]
    assert table.type == "String"
    assert table.value.count("\n") == 4, "the &#10; references are line breaks"
    bound: dict[str, dict[str, object]] = {"controller": {}, "plant": {}}
    for name, parameter in read.items():
        element, _, variable = name.partition(".")
        bound[element][variable] = parameter.value
    got = _split_run(fmus, bound)
    expected = monolithic(fmus, {"reference.source": 3, "reference.table": table.value})
    assert got.view(np.uint64).tolist() == expected.view(np.uint64).tolist()
    vd = len(STATE) + CONTROLLER_SIGNALS.index("vd")
    assert got[4000, vd] == 0.3, "the run follows the table (vd = 0.3 at t = 40 s)"
