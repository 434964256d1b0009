"""Bad input: out-of-range parameters give fmi2Error from initialization with a message naming variable, value and
allowed range; NaN/inf inputs give fmi2Error from doStep; the host process survives and can go on."""

from __future__ import annotations

import math

import pytest
from fmpy.fmi1 import FMICallException

from support.fmu_test_harness import Unpacked, free, run_steps

FMI2_ERROR = 3

BAD_PARAMETERS = [
    ("VehicleSuspension", {"m_tire": -30.0}, "m_tire = -30.0 kg is not allowed: must be in [0.001, 100000.0]"),
    ("VehicleSuspension", {"c_suspension": math.nan}, "c_suspension = nan N.s/m is not allowed: must be finite"),
    ("RoadProfile", {"road_class": 9}, "road_class = 9 is not allowed: must be in [1, 8]"),
    ("RoadProfile", {"profile": 1, "n_min": 3.0, "n_max": 2.0}, "n_min = 3.0 1/m is not allowed: must be < n_max"),
    ("RoadProfile", {"speed": 0.0}, "speed = 0.0 m/s is not allowed: must be in [0.001, 100.0]"),
    ("CargoSecuring", {"m_cargo": -1.0}, "m_cargo = -1.0 kg is not allowed: must be in [0.001, 1000000.0]"),
    ("CargoSecuring", {"stiffness_model": 2}, "stiffness_model = 2 is not allowed: must be in [0, 1]"),
    ("CargoSecuring", {"pretension_strain": 1.5}, "pretension_strain = 1.5 1 is not allowed: must be in [0.0, 1.0]"),
]


@pytest.mark.slow
@pytest.mark.parametrize("model, parameters, message", BAD_PARAMETERS,
                         ids=[f"{m}-{'-'.join(p)}" for m, p, _ in BAD_PARAMETERS])
def test_out_of_range_parameter(built_fmus, model, parameters, message):
    unpacked = Unpacked(built_fmus[model])
    try:
        inst = unpacked.instantiate(parameters=parameters, initialize=False)
        with pytest.raises(FMICallException) as info:
            inst.slave.exitInitializationMode()
        assert info.value.status == FMI2_ERROR
        assert message in inst.log_text()
        free(inst)
        # the host survives: a fresh instance of the same FMU initializes and steps
        good = unpacked.instantiate("good")
        run_steps(good, 0.0, 1e-3, 3)
        free(good)
    finally:
        unpacked.close()


NON_FINITE = [("VehicleSuspension", "z_road"), ("VehicleSuspension", "F_cargo"), ("CargoSecuring", "z_platform"),
              ("CargoSecuring", "v_platform")]


@pytest.mark.parametrize("value", [math.nan, math.inf], ids=["nan", "inf"])
@pytest.mark.parametrize("model, name", NON_FINITE, ids=[f"{m}-{n}" for m, n in NON_FINITE])
def test_non_finite_input(built_fmus, model, name, value):
    unpacked = Unpacked(built_fmus[model])
    try:
        inst = unpacked.instantiate()
        run_steps(inst, 0.0, 1e-3, 2)
        inst.set(**{name: value})
        with pytest.raises(FMICallException) as info:
            inst.slave.doStep(2e-3, 1e-3)
        assert info.value.status == FMI2_ERROR
        assert f"input {name} = {value!r} at t = 0.002 s is not allowed: must be finite" in inst.log_text()
        free(inst)
    finally:
        unpacked.close()


BAD_ACCESS = [
    ("set an output", lambda inst, vr: inst.slave.setReal([vr["F_platform"][0]], [1.0]),
     "fmi2SetReal of F_platform (value reference {F_platform}) is not allowed: it is a output variable"),
    ("set a calculated parameter", lambda inst, vr: inst.slave.setReal([vr["strength"][0]], [1.0]),
     "fmi2SetReal of strength (value reference {strength}) is not allowed: it is a calculatedParameter variable"),
    ("set a fixed parameter after initialization", lambda inst, vr: inst.slave.setReal([vr["m_cargo"][0]], [2e3]),
     "fmi2SetReal of m_cargo = 2000.0 is not allowed after initialization: it is a fixed parameter"),
    ("get an unknown value reference", lambda inst, vr: inst.slave.getReal([9999]),
     "fmi2GetReal: value reference 9999 is no variable of CargoSecuring"),
    ("get a Boolean as Real", lambda inst, vr: inst.slave.getReal([vr["slack"][0]]),
     "fmi2GetReal: value reference {slack} is slack, not a Real variable of CargoSecuring"),
    ("set a Real as Integer", lambda inst, vr: inst.slave.setInteger([vr["m_cargo"][0]], [1]),
     "fmi2SetInteger: value reference {m_cargo} is m_cargo, not a Integer variable of CargoSecuring"),
]


@pytest.mark.parametrize("what, call, message", BAD_ACCESS, ids=[w for w, _, _ in BAD_ACCESS])
def test_bad_get_or_set_is_an_error_not_a_fatal(built_fmus, what, call, message):
    """FMI 2.0 allows fmi2Set only on inputs and parameters (fixed ones before initialization ends) and fmi2Get/
    fmi2Set only with value references of the call's type: fmi2Error with the variable named (pythonfmu 0.7
    raised, i.e. fmi2Fatal and a freed instance, or silently set an output). The instance stays usable."""
    unpacked = Unpacked(built_fmus["CargoSecuring"])
    try:
        inst = unpacked.instantiate()
        run_steps(inst, 0.0, 1e-3, 2)
        before = inst.get("z_cargo", "F_platform", "strength", "m_cargo")
        with pytest.raises(FMICallException) as info:
            call(inst, unpacked.variables)
        assert info.value.status == FMI2_ERROR
        assert message.format(**{n: vr for n, (vr, _) in unpacked.variables.items()}) in inst.log_text()
        assert inst.get("z_cargo", "F_platform", "strength", "m_cargo") == before  # nothing changed
        run_steps(inst, 2e-3, 1e-3, 2)  # and it goes on stepping
        free(inst)
    finally:
        unpacked.close()


def test_parameters_and_inputs_can_be_set_in_initialization(built_fmus):
    unpacked = Unpacked(built_fmus["CargoSecuring"])
    try:
        inst = unpacked.instantiate(parameters={"m_cargo": 2500.0, "stiffness_model": 1}, initialize=False)
        inst.set(z_platform=1e-3, v_platform=0.0)
        inst.slave.exitInitializationMode()
        assert inst.get("m_cargo", "stiffness_model", "z_platform") == [2500.0, 1, 1e-3]
        # with the cargo at rest 1 mm below the platform the ropes push it up: F_platform = -K_zz * 1 mm < 0
        assert inst.get("F_platform")[0] < -4e3
        free(inst)
    finally:
        unpacked.close()


@pytest.mark.parametrize("model", ["RoadProfile", "VehicleSuspension", "CargoSecuring"])
def test_wrong_guid_is_refused_with_both_guids_named(built_fmus, model, tmp_path):
    """FMI 2.0.4 section 2.1.5: the GUID the host passes must be the FMU's (pythonfmu alone accepts any); the
    same row of the bad-call table the native FMUs pass (tests/fmus/test_native_fmus.py)."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE

    md = read_model_description(str(built_fmus[model]))
    wrong = "{00000000-1111-2222-3333-444444444444}"
    messages = []
    callbacks = fmi2CallbackFunctions()
    callbacks.logger = fmi2CallbackLoggerTYPE(lambda env, name, status, category, message: messages.append(
        message.decode("utf-8", "replace")))
    slave = FMU2Slave(guid=wrong, unzipDirectory=extract(str(built_fmus[model]), str(tmp_path / "x")),
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName="bad")
    try:
        with pytest.raises(Exception, match="nstantiate"):
            slave.instantiate(callbacks=callbacks)
    finally:
        slave.freeLibrary()  # nothing is called on the NULL instance
    text = " ".join(messages)
    assert f"the GUID {wrong} given by the host does not match this FMU's {md.guid}" in text, text


def test_null_callbacks_give_null_not_a_crash(built_fmus, tmp_path):
    """The bad-call table's NULL-callbacks row (tests/fmus/test_native_fmus.py) against a pythonfmu FMU: NULL."""
    import ctypes

    from fmpy import extract, read_model_description

    md = read_model_description(str(built_fmus["VehicleSuspension"]))
    folder = extract(str(built_fmus["VehicleSuspension"]), str(tmp_path / "x"))
    library = ctypes.CDLL(f"{folder}/binaries/linux64/{md.coSimulation.modelIdentifier}.so")
    library.fmi2Instantiate.restype = ctypes.c_void_p
    library.fmi2Instantiate.argtypes = [ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_char_p,
                                        ctypes.c_void_p, ctypes.c_int, ctypes.c_int]
    assert library.fmi2Instantiate(b"x", 1, md.guid.encode(), b"", None, 0, 0) is None
