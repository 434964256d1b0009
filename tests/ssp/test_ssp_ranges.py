"""Start values outside an FMU's declared [min, max] are bad input, caught by the loader before instantiation."""

import pytest

from cargo_cosim.cli import run_ssp_main
from cargo_cosim.errors import OptionError, SspError
from cargo_cosim.ssp import load_system


def test_set_out_of_range_is_an_option_error(system_ssp):
    with pytest.raises(OptionError, match=r"cargo\.m_cargo = -1\.0 is below the FMU's minimum \(allowed \[0\.001, "):
        load_system(system_ssp, overrides=["cargo.m_cargo=-1"])
    with pytest.raises(OptionError, match=r"road\.road_class = 9 is above the FMU's maximum \(allowed \[1, 8\]\)"):
        load_system(system_ssp, overrides=["road.road_class=9"])


def test_binding_out_of_range_names_the_file(system_ssp, tmp_path):
    ssv = tmp_path / "bad.ssv"
    ssv.write_text(
        '<?xml version="1.0" encoding="UTF-8"?>\n'
        '<ssv:ParameterSet xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" '
        'version="1.0" name="bad"><ssv:Parameters>'
        '<ssv:Parameter name="vehicle.k_tire"><ssv:Real value="-4"/></ssv:Parameter>'
        "</ssv:Parameters></ssv:ParameterSet>\n"
    )
    with pytest.raises(SspError, match=r"out of range: vehicle\.k_tire = -4\.0 is below"):
        load_system(system_ssp, parameter_set=str(ssv))


def test_cli_exit_code_2(system_ssp, capsys):
    assert run_ssp_main([str(system_ssp), "--set", "cargo.m_cargo=-1", "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err and "m_cargo" in err
