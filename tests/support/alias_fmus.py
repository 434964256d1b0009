"""Test FMUs with aliases (another name for one variable), made from FMUs of ours by editing modelDescription.xml.

- :func:`build_gain3_aliased`: FMI 3.0, ``tests/support/Gain3`` (same C source) whose k, u, y and bias get one
  ``<Alias>`` each (:data:`GAIN3_ALIASES`).
- :func:`alias_fmi2`: FMI 2.0, a copy of the pythonfmu ``MiniGain`` (``mini_fmu_sources``) with two more
  ScalarVariables on the value references of u and y (:data:`MINIGAIN_ALIASES`): FMI 2.0's alias sets.
"""

from __future__ import annotations

import re
import zipfile
from pathlib import Path

from support.counter3_fmu import SUPPORT_DIR, build_fmu3

#: The FMI 3.0 aliases of :func:`build_gain3_aliased`: variable -> the ``<Alias>`` element it gets
GAIN3_ALIASES = {
    "k": '<Alias name="gains" description="k under another name"/>',
    "u": '<Alias name="uu" description="u under another name"/>',
    "y": '<Alias name="yy" description="y under another name"/>',
    "bias": '<Alias name="offset" description="bias under another name"/>',
}


def build_gain3_aliased(out_dir: Path) -> Path:
    """Gain3 (same binary) whose modelDescription gives k, u, y and bias one ``<Alias>`` each
    (:data:`GAIN3_ALIASES`; FMI 3.0 section 2.4.7.1: after the ``<Dimension>`` elements); the .fmu path.

    Not the shared Gain3: ``fmpy.validation.validate_fmu`` (0.3.32) lists the aliases as variables of their own,
    so it expects the output alias yy among ModelStructure's InitialUnknowns, which FMI 3.0 does not (an alias is
    not a variable); the test of this FMU asserts that this is its only problem."""
    text = (SUPPORT_DIR / "Gain3" / "modelDescription.xml").read_text(encoding="utf-8")
    for name, alias in GAIN3_ALIASES.items():
        # <Float64 name=... .../> or <Float64 name=... ...>children</Float64>: the alias goes last among the children
        text, count = re.subn(rf'(<Float64 name="{name}" [^>]*?)(?:/>|>(.*?)</Float64>)',
                              lambda m, alias=alias: f"{m.group(1)}>{m.group(2) or ''}{alias}</Float64>", text)
        assert count == 1, name
    return build_fmu3("Gain3", out_dir, text)


#: The FMI 2.0 aliases of :func:`alias_fmi2`: name -> the MiniGain variable whose value reference (2: u, 3: y) and
#: type it shares
MINIGAIN_ALIASES = {"u_alias": "u", "y_alias": "y"}

_MINIGAIN_ALIAS_VARIABLES = '''\t\t<ScalarVariable name="u_alias" valueReference="2" causality="input">
\t\t\t<Real start="0"/>
\t\t</ScalarVariable>
\t\t<ScalarVariable name="y_alias" valueReference="3" causality="output">
\t\t\t<Real/>
\t\t</ScalarVariable>
'''


def alias_fmi2(mini_gain: Path, out: Path) -> Path:
    """A copy of the pythonfmu ``MiniGain.fmu`` at ``mini_gain`` (same binary and resources) whose
    modelDescription ends ModelVariables with u_alias (value reference 2, u's: an input with u's start 0) and
    y_alias (3, y's: an output, listed in ModelStructure/Outputs as index 10 after y's 4); written to ``out``.
    The pythonfmu binary gets and sets by value reference, so an alias reads and writes the same attribute."""
    with zipfile.ZipFile(mini_gain) as source, zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as target:
        for item in source.infolist():
            data = source.read(item.filename)
            if item.filename == "modelDescription.xml":
                text = data.decode("utf-8")
                for name, value_reference in (("u", 2), ("y", 3)):  # the layout this edit relies on
                    assert f'name="{name}" valueReference="{value_reference}"' in text, name
                text = text.replace("\t</ModelVariables>", _MINIGAIN_ALIAS_VARIABLES + "\t</ModelVariables>", 1)
                outputs = '\t\t\t<Unknown index="8"/>\n'
                assert text.count(outputs) == 1
                data = text.replace(outputs, outputs + '\t\t\t<Unknown index="10"/>\n').encode("utf-8")
            target.writestr(item, data)
    return out
