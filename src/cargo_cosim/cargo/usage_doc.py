"""The README section "Using the FMUs in another simulator", rendered from the built FMUs' modelDescriptions.

``render_usage_section(fmus)`` returns the Markdown (host requirements, the commands that ran here, and the
variable tables read from each modelDescription.xml, so units and descriptions are never typed twice);
``update_readme(readme, fmus)`` replaces the text between ``<!-- fmu-usage:start -->`` and
``<!-- fmu-usage:end -->`` in the file it is given: ``cargo-cosim build --readme README.md`` calls it (nothing
writes a README unless asked).
"""

from __future__ import annotations

from pathlib import Path
from typing import Mapping

from ..errors import UserInputError

START, END = "<!-- fmu-usage:start -->", "<!-- fmu-usage:end -->"

_HOSTS = """\
The Python FMUs (`cargo-cosim build` writes them to `models/build/`) are FMI 2.0 co-simulation FMUs made with
[pythonfmu](https://github.com/NTNU-IHB/PythonFMU)'s authoring API: their binary runs the model's Python code in
the host process. Each FMU carries its own copy of the physics layer and of pythonfmu under a unique package name
(`cargo_cosim_<Model>_<digest>_lib`), so `cargo_cosim` need not be installed and two FMUs (or two versions of one)
never share modules. (The native FMUs, `<Model>C.fmu` and `<Model>C3.fmu`, contain no Python and need none of
the following: see "Native FMUs for other simulators" above.) What a host needs:

- **Python 3 with numpy and scipy** importable (tested: CPython 3.11, numpy 2, scipy 1.17). Binaries: linux64
  (cargo-cosim's own FMI 2.0 binary, `fmi/binary/`) and win64 (pythonfmu 0.7's prebuilt library as is: there a
  model error is reported as fmi2Discard or fmi2OK with the message logged, not as the fmi2Error below).
- **Python hosts** (FMPy, libcosimpy, PyFMI): nothing else; the FMU uses the host's interpreter.
- **Non-Python hosts** (ecos, the cosim CLI, OMSimulator, ...): the FMU's binary does not link libpython, so
  it loads it (globally) itself, from the first of: `$CARGO_COSIM_LIBPYTHON` (a path; nothing else is tried);
  the libpython of `$CARGO_COSIM_PYTHON` (a `python3` executable; nothing else is tried);
  `<prefix>/lib/libpython3.Y.so[.1.0]` for each `PYTHONPATH` entry `<prefix>/lib/python3.Y/...`; the libpython of
  the `python3` on `PATH`; `libpython3.Y.so.1.0` on the loader's path. When the library comes from a `python3`
  (`CARGO_COSIM_PYTHON` or `PATH`), the embedded interpreter starts as that `python3` would, with its
  `sys.path`: a virtual environment's `python3` brings the venv's site-packages. So the simplest instruction for a
  host is `CARGO_COSIM_PYTHON=<the python3 that has numpy and scipy>` (in a venv: `.venv/bin/python3`), or
  `PYTHONPATH=.../site-packages` where numpy and scipy are; preloading libpython
  (`LD_PRELOAD=.../libpython3.11.so`) still works and then nothing is searched. The FMU starts the interpreter
  once per process and never finalizes it (pythonfmu's own library did, and aborted hosts at exit now and then:
  "corrupted double-linked list").
- **Speed**: fmi2Get/fmi2Set and fmi2DoStep go from the FMU's binary straight into the model's Python methods,
  through a callable bound once to each value-reference array (about 0.7 us less per call than pythonfmu's
  library).
- **If Python or numpy cannot be found**, `fmi2Instantiate` returns NULL and logs the cause and the fix
  ("set CARGO_COSIM_PYTHON to a python3 that has numpy and scipy (a venv's bin/python3 works), or preload
  libpython3.X.so (LD_PRELOAD) and put numpy and scipy on PYTHONPATH"), also on stderr. FMPy and libcosim then
  refuse the FMU. ecos 0.7.2 ignores the NULL and every status (it used to write all-zero results and exit 0); the
  FMU ends such a host at its first call on the NULL instance, exit status 1.

ecos (the native executable in the `ecospy` wheel), exactly as run by `tests/fmus/test_fmus_host_environment.py`
and (with libpython preloaded) `tests/fmus/test_fmus_thirdparty.py`:

```bash
apt-get update && apt-get install -y libtbb12          # Debian: ecos links libtbb.so.12
ECOS=$(python3 -c "import ecospy, pathlib; print(pathlib.Path(ecospy.__file__).parent / 'binaries' / 'ecos')")
cp "$ECOS" /tmp/ecos && chmod +x /tmp/ecos             # the wheel installs it without the executable bit
# the python3 with numpy and scipy (in a venv: the venv's; its site-packages come with it)
CARGO_COSIM_PYTHON=$(python3 -c "import sys; print(sys.executable)") /tmp/ecos simulate \\
    --path models/build/RoadProfile.fmu --stopTime 10 --stepSize 0.001 --noParallel -l warn  # writes RoadProfile.csv
# or by PYTHONPATH, with libpython preloaded (then the FMU searches nothing):
SITE=$(python3 -c "import sysconfig as s; print(s.get_paths()['purelib'])")
LIBPY=$(python3 -c "import sysconfig as s; print(s.get_config_var('LIBDIR') + '/' + s.get_config_var('LDLIBRARY'))")
LD_PRELOAD=$LIBPY PYTHONPATH=$SITE /tmp/ecos simulate --path models/build/RoadProfile.fmu \\
    --stopTime 10 --stepSize 0.001 --noParallel -l warn
```

With `PYTHONPATH` alone, an entry `<prefix>/lib/python3.11/site-packages` leads the FMU to
`<prefix>/lib/libpython3.11.so.1.0`; a venv has no libpython of its own, so there the FMU goes on to the `python3`
on `PATH`. (ecos 0.7.2 dies of SIGFPE when a run has fewer than 10 steps: its progress output divides by
steps / 10.) libcosim through libcosimpy:

```python
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimSlave import CosimLocalSlave
ex = CosimExecution.from_step_size(step_size=1_000_000)                 # ns
road = ex.add_local_slave(CosimLocalSlave(fmu_path="models/build/RoadProfile.fmu", instance_name="road"))
ex.simulate_until(target_time=10_000_000_000)
```

Behaviour a host can rely on:

- **Errors**: a parameter outside its declared `[min, max]` (or rejected by the physics, e.g. `n_min >= n_max`)
  makes `fmi2ExitInitializationMode` return fmi2Error with a log message naming the variable, its value and the
  allowed range; a NaN/inf input makes `fmi2DoStep` return fmi2Error. The instance and the process survive (free
  it or try again). Errors and warnings are always passed to the host's logger; OK messages only with debug
  logging on.
- **State**: `canGetAndSetFMUstate` and `canSerializeFMUstate` are true; a state holds the complete internal
  state (integrator state, RNG state and grid position of the noise road), so a master can roll back a step.
- **Outputs with direct feedthrough** are declared in `ModelStructure/Outputs` (`a_platform` on the vehicle's
  inputs, `F_platform` and the rope outputs on the cargo's) and are recomputed when an input is set; all other
  outputs depend on the internal state only. Road and cargo physics do not depend on the communication step
  beyond the zero-order hold of the inputs (exact or fixed internal fine-grid integration).
- **Reproducible**: the same sources give a byte-identical FMU, and the GUID is derived from its content.
"""


def _variables_table(fmu: Path) -> str:
    from fmpy import read_model_description  # noqa: PLC0415 - FMPy only needed to render the docs

    md = read_model_description(str(fmu))
    lines = [f"**{md.modelName}** ({md.description})", "",
             "| variable | causality | variability | type | unit | start | range | description |",
             "|---|---|---|---|---|---|---|---|"]
    for v in md.modelVariables:
        low = "" if v.min is None else v.min
        high = "" if v.max is None else v.max
        bounds = f"[{low}, {high}]" if (low != "" or high != "") else ""
        lines.append(f"| `{v.name}` | {v.causality} | {v.variability} | {v.type} | {v.unit or ''} | "
                     f"{_start_text(v)} | {bounds} | {v.description} |")
    return "\n".join(lines)


def _start_text(variable) -> str:
    """The start value as a reader wants it: a Real that needs more than 12 significant digits is shown to 12
    (0.8 g as 7.848, not as the exact double 7.848000000000001 that the modelDescription holds), others as is."""
    if variable.start is None:
        return ""
    if variable.type == "Real":
        value = float(variable.start)
        short = format(value, ".12g")
        return repr(value) if float(short) == value else short
    return str(variable.start)


def render_usage_section(fmus: Mapping[str, Path]) -> str:
    """Markdown of the section (without the markers), variable tables from ``fmus`` (name -> .fmu path)."""
    parts = [_HOSTS, "Variables (generated from the modelDescriptions by `cargo-cosim build --readme README.md`):"]
    parts += [_variables_table(Path(path)) for _, path in sorted(fmus.items(), key=lambda item: _ORDER(item[0]))]
    return "\n\n".join(parts) + "\n"


def _ORDER(name: str) -> int:  # noqa: N802 - a sort key, road -> vehicle -> cargo
    order = ("RoadProfile", "VehicleSuspension", "CargoSecuring")
    return order.index(name) if name in order else len(order)


def current_section(readme: Path) -> str:
    """The text between the markers of ``readme`` (raises UserInputError if a marker is missing)."""
    text = Path(readme).read_text(encoding="utf-8")
    if START not in text or END not in text:
        raise UserInputError(f"{readme}: markers {START} / {END} not found")
    return text.split(START, 1)[1].split(END, 1)[0].strip("\n") + "\n"


def update_readme(readme: Path, fmus: Mapping[str, Path]) -> bool:
    """Replace the section between the markers; returns True if the file changed."""
    readme = Path(readme)
    text = readme.read_text(encoding="utf-8")
    current_section(readme)
    head, rest = text.split(START, 1)
    _, tail = rest.split(END, 1)
    new = f"{head}{START}\n{render_usage_section(fmus)}{END}{tail}"
    if new == text:
        return False
    readme.write_text(new, encoding="utf-8")
    return True
