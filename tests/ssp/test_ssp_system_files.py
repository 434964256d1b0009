"""Our system files in ssp/: generated = committed, schema-valid, consistent, loadable with the real FMUs and in
libcosim (a third-party SSP host)."""

from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from cargo_cosim.cargo.system import PARAMETER_SETS, generated_files
from cargo_cosim.ssp import load_system, read_ssd, read_ssv, unpack_ssp

REPO = Path(__file__).resolve().parents[2]
SSP_DIR = REPO / "ssp"


def test_committed_files_equal_generated():
    # regenerate with: python -m cargo_cosim.cargo.system ssp
    for rel, data in generated_files().items():
        assert (SSP_DIR / rel).read_bytes() == data, f"ssp/{rel} is stale"


def test_files_validate_against_ssp10_xsd():
    # read_* validate against fmpy's SSP 1.0 XSDs and raise SspSchemaError otherwise
    for name in ("SystemStructure.ssd", "literal-eq13.ssd"):
        ssd = read_ssd(SSP_DIR / name)
        assert ssd.version == "1.0"
        assert ssd.default_experiment.step_size == 1e-3 and ssd.default_experiment.stop_time == 60.0
    for name in PARAMETER_SETS:
        assert read_ssv(SSP_DIR / "resources" / f"{name}.ssv").name == name


def test_default_binding_equals_paper_sine_ssv():
    ssd = read_ssd(SSP_DIR / "SystemStructure.ssd")
    inline = {}
    for comp in ssd.system.elements:
        (binding,) = comp.bindings
        assert binding.values.name == "paper-sine"
        inline.update({f"{comp.name}.{p.name}": (p.type, p.value, p.unit) for p in binding.values.parameters})
    ssv = read_ssv(SSP_DIR / "resources" / "paper-sine.ssv")
    assert inline == {p.name: (p.type, p.value, p.unit) for p in ssv.parameters}
    # paper Sect. 3: 0.33 Hz at 60 km/h => wavelength = v / f
    assert inline["road.wavelength"][1] == pytest.approx(16.6667 / 0.33, rel=1e-15)


def test_connections_as_specified():
    conns = {c.describe() for c in read_ssd(SSP_DIR / "SystemStructure.ssd").system.connections}
    assert conns == {"road.z -> vehicle.z_road", "road.dz -> vehicle.dz_road",
                     "vehicle.z_platform -> cargo.z_platform", "vehicle.v_platform -> cargo.v_platform",
                     "cargo.F_platform -> vehicle.F_cargo"}
    literal = {c.describe() for c in read_ssd(SSP_DIR / "literal-eq13.ssd").system.connections}
    assert literal == conns - {"cargo.F_platform -> vehicle.F_cargo"}


def test_loads_with_real_fmus(system_ssp):
    flat = load_system(system_ssp)
    assert flat.warnings == ()
    assert [c.name for c in flat.components] == ["road", "vehicle", "cargo"]
    assert all((c.factor, c.offset, c.mapping) == (1.0, 0.0, None) for c in flat.connections)
    assert flat.component("road").start_values["profile"] == 0
    assert flat.component("cargo").start_values == {"m_cargo": 3000.0, "stiffness_model": 0,
                                                     "k_securing": 8e4, "c_securing": 1.2e3}


@pytest.mark.parametrize("pset, profile, stiffness_model", [
    ("paper-sine", 0, 0), ("class-E-60kmh", 2, 0), ("ropes-class-E-60kmh", 2, 1), ("harmonic-class-E-60kmh", 1, 0)])
def test_parameter_sets_with_real_fmus(system_ssp, pset, profile, stiffness_model):
    flat = load_system(system_ssp, parameter_set=pset)
    assert flat.warnings == ()
    assert flat.component("road").start_values["profile"] == profile
    assert flat.component("cargo").start_values["stiffness_model"] == stiffness_model
    if profile != 0:
        assert flat.component("road").start_values["road_class"] == 5  # ISO 8608 class E
    if profile == 1:  # harmonic superposition over the standard's band 0.011..2.83 cycles/m
        road = flat.component("road").start_values
        assert (road["n_min"], road["n_max"], road["harmonics"]) == (0.011, 2.83, 200)


def test_literal_eq13_variant_with_real_fmus(system_ssp):
    flat = load_system(system_ssp, variant="literal-eq13", parameter_set="class-E-60kmh")
    assert "vehicle.F_cargo" not in {str(c.target) for c in flat.connections}
    sv = flat.component("vehicle").start_values
    assert (sv["k_ground"], sv["c_ground"]) == (8e4, 1.2e3)  # paper Table 3 k3, c3


LIBCOSIM_SCRIPT = textwrap.dedent("""
    import sys
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimObserver import CosimObserver
    ex = CosimExecution.from_ssp_file(sys.argv[1])
    names = {s.name.decode(): s.index for s in ex.slave_infos()}
    obs = CosimObserver.create_last_value()
    ex.add_observer(obs)
    refs = {v.name.decode(): v.reference for v in ex.slave_variables(names["vehicle"])}
    ex.step(1)
    print("TIME", ex.status().current_time)
    print("KGROUND", obs.last_real_values(names["vehicle"], [refs["k_ground"]])[0])
    print("SLAVES", ",".join(sorted(names)))
""")


@pytest.mark.thirdparty
@pytest.mark.parametrize("which", ["ssp", "variant"])
def test_libcosim_runs_our_ssd(system_ssp, which, tmp_path):
    pytest.importorskip("libcosimpy.CosimExecution")
    if which == "ssp":
        target, k_ground = system_ssp, 0.0
    else:  # libcosim loads an .ssd file directly; the variant lives beside SystemStructure.ssd
        target, k_ground = unpack_ssp(system_ssp) / "literal-eq13.ssd", 8e4
    script = tmp_path / "run_libcosim.py"
    script.write_text(LIBCOSIM_SCRIPT)
    proc = subprocess.run([sys.executable, str(script), str(target)], capture_output=True, text=True,
                          timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    out = dict(line.split(" ", 1) for line in proc.stdout.splitlines() if line.split(" ", 1)[0] in
               ("TIME", "KGROUND", "SLAVES"))
    # one step = baseStepSize of the com.opensimulationplatform annotation, 1 ms = 1e6 ns
    assert int(out["TIME"]) == 1_000_000
    # our inline component-level default binding reached the FMU (FMU default k_ground is 0)
    assert float(out["KGROUND"]) == k_ground
    assert out["SLAVES"] == "cargo,road,vehicle"


@pytest.mark.thirdparty
def test_native_ecos_runs_our_ssd_with_its_bindings(system_ssp, tmp_path, ecos_executable):
    import os
    import shutil
    import sysconfig

    ecos = ecos_executable
    # ecos reads SystemStructure.ssd only: put the literal-eq13 variant in its place in a copy of the archive
    folder = tmp_path / "variant"
    shutil.copytree(unpack_ssp(system_ssp), folder)
    shutil.copy2(folder / "literal-eq13.ssd", folder / "SystemStructure.ssd")
    libpython = Path(sysconfig.get_config_var("LIBDIR")) / sysconfig.get_config_var("LDLIBRARY")
    # PYTHONPATH: this interpreter's sys.path (in a plain venv the base Python's own site-packages lack numpy)
    env = {"PATH": os.environ.get("PATH", "/usr/bin:/bin"), "HOME": str(tmp_path), "LD_PRELOAD": str(libpython),
           "PYTHONPATH": os.pathsep.join(p for p in sys.path if p and os.path.isdir(p))}
    # ecos applies a component-level parameter set only when named (our inline default binding is "paper-sine")
    command = [str(ecos), "simulate", "--path", str(folder), "--stopTime", "0.01", "--stepSize", "0.001",
               "--parameterSet", "paper-sine", "--noParallel", "-l", "warn"]
    result = subprocess.run(command, cwd=tmp_path, env=env, capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stdout + result.stderr
    import csv

    rows = list(csv.reader(open(tmp_path / "variant.csv")))
    header = [h.strip() for h in rows[0]]
    last = dict(zip(header, (v.strip() for v in rows[-1])))
    assert float(last["vehicle::k_ground[REAL]"]) == 8e4  # the variant's inline binding (FMU default 0)
    assert float(last["road::wavelength[REAL]"]) == pytest.approx(16.6667 / 0.33, abs=1e-6)  # 6 decimals in CSV
    times = [float(r[header.index("time")]) for r in rows[1:]]
    assert times == pytest.approx([0.001 * k for k in range(len(times))], abs=1e-9) and len(times) >= 10
