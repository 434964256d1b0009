"""``load_system``: from an .ssp / folder / .ssd path to a checked, resolved :class:`FlatSystem`."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Dict, Mapping, Optional, Sequence, Tuple, Union

from ..errors import OptionError, SspError
from ..variables import Causality, coerce
from .archive import unpack_ssp
from .bindings import collect_bindings
from .connect import flatten_connections
from .flat import INTEGER_RANGES, DefaultExperiment, FlatComponent, FlatSystem, ScalarValue, VariableType
from .fmuinfo import FmuInfo
from .model import ParameterSet, SystemStructure
from .reader import read_ssd, read_ssv
from .signal_dictionary import resolve_signal_dictionaries
from .structural import Override, configure, constant_values
from .tree import Node, Tree, build_tree

__all__ = ["load_system", "locate", "parse_override", "register_variant_aliases"]

SSD_NAME = "SystemStructure.ssd"

_VARIANT_ALIASES: Dict[str, str] = {}
"""Former variant names -> current ones, registered by the packages that define systems (the cargo product:
:mod:`cargo_cosim.cargo`); ``--variant`` still takes a former name when the system has no file of that name."""


def register_variant_aliases(aliases: Mapping[str, str]) -> None:
    """Let ``variant=OLD`` open ``NEW.ssd`` for each ``OLD -> NEW`` of ``aliases`` (a variant renamed)."""
    for old, new in aliases.items():
        known = _VARIANT_ALIASES.setdefault(old, new)
        if known != new:
            raise ValueError(f"variant alias {old!r} registered twice: -> {known!r} and -> {new!r}")


def locate(path: Union[str, Path]) -> Tuple[Path, Path, Optional[Path]]:
    """Return (folder holding the SSD, default SSD file, archive extraction root or None) for ``path``."""
    path = Path(path)
    if not path.exists():
        raise SspError(f"{path}: file not found")
    if path.is_dir():
        ssd = path / SSD_NAME
        if not ssd.is_file():
            raise SspError(f"{path}: {SSD_NAME} missing in the folder")
        return path, ssd, None
    if path.suffix.lower() == ".ssd":
        return path.parent, path, None
    root = unpack_ssp(path)
    return root, root / SSD_NAME, root


def _variant(folder: Path, default: Path, variant: Optional[str], shown: Path) -> Path:
    """The variant's .ssd beside SystemStructure.ssd: ``variant`` is its stem, with or without ``.ssd``.
    ``shown`` is the system path the user gave (errors name it, not a cache folder the archive was unpacked to)."""
    if variant is None:
        return default
    stem = variant[:-4] if variant.lower().endswith(".ssd") else variant
    if stem in _VARIANT_ALIASES and not (folder / f"{stem}.ssd").is_file():
        stem = _VARIANT_ALIASES[stem]  # a former name of a registered variant (e.g. renamed without dots)
    candidate = folder / f"{stem}.ssd"
    if stem in ("", ".", "..") or "/" in stem or "\\" in stem or not candidate.is_file():
        known = sorted(p.stem for p in folder.glob("*.ssd") if p.name != SSD_NAME)
        raise SspError(f"{shown}: unknown variant {variant!r} (a variant is the name of an .ssd beside "
                       f"{SSD_NAME} in the system; available: {', '.join(known) or 'none'})")
    return candidate


def _parameter_set(folder: Path, name: Optional[str], shown: Path) -> Optional[ParameterSet]:
    """``name``: a path to an .ssv file, or the name (with or without ``.ssv``) of one in the system's
    ``resources/``. ``shown``: see :func:`_variant`."""
    if name is None:
        return None
    as_path = Path(name)
    if as_path.suffix.lower() == ".ssv" and as_path.is_file():
        return read_ssv(as_path)
    stem = name[:-4] if name.lower().endswith(".ssv") else name
    candidate = folder / "resources" / f"{stem}.ssv"
    if "/" not in stem and "\\" not in stem and stem not in ("", ".", "..") and candidate.is_file():
        return read_ssv(candidate)
    known = sorted(p.stem for p in (folder / "resources").glob("*.ssv"))
    if as_path.suffix.lower() == ".ssv" and ("/" in name or "\\" in name):
        raise SspError(f"--parameter-set {name}: no such file")
    raise SspError(f"{shown}: unknown parameter set {name!r} (available: {', '.join(known) or 'none'}, or a path "
                   "to an .ssv file)")


_INTEGERS = (VariableType.INTEGER, VariableType.INT64, VariableType.UINT64)


def parse_override(tree: Tree, text: str) -> Tuple[str, str, ScalarValue]:
    """Parse ``component.variable=value`` against the FMU's declared type; OptionError when it does not fit."""
    if "=" not in text:
        raise OptionError(f"--set {text!r}: expected component.variable=value")
    name, raw = (s.strip() for s in text.split("=", 1))
    comps = sorted((n.path for n in tree.components), key=len, reverse=True)
    comp = next((c for c in comps if name.startswith(c + ".")), None)
    if comp is None:
        raise OptionError(f"--set {text!r}: {name!r} does not start with a component name "
                          f"(components: {sorted(comps)})")
    var_name = name[len(comp) + 1:]
    var = tree.fmu_variable(comp, var_name)
    if var is None:
        raise OptionError(f"--set {text!r}: component {comp!r} has no variable {var_name!r}")
    if not var.settable_before_init:
        raise OptionError(f"--set {text!r}: {name} has causality {var.causality.value!r} and cannot be set")
    bad = OptionError(f"--set {text!r}: {raw!r} is not a valid {var.type.value} value for {name}")
    try:
        value = coerce(raw, var.type, dict(var.enum_items))  # an integer exact at any width (a Python int)
    except ValueError:
        raise bad from None
    if isinstance(value, float) and not math.isfinite(value):
        raise bad
    bounds = INTEGER_RANGES.get(var.fmi_type or var.type.value) if var.type in _INTEGERS else None
    if bounds is not None and isinstance(value, int) and not bounds[0] <= value <= bounds[1]:
        raise OptionError(f"--set {text!r}: {name} = {value} is outside the range of its type "
                          f"{var.fmi_type} [{bounds[0]}, {bounds[1]}]")
    problem = var.out_of_range(value)
    if problem:
        raise OptionError(f"--set {text!r}: {name} = {value!r} is {problem}")
    return comp, var_name, value


def _fmu(node: Node) -> FmuInfo:
    """A component node's FMU (build_tree refuses a tree where one is missing)."""
    if node.fmu is None:  # pragma: no cover - build_tree raises for it first
        raise SspError(f"component {node.path!r}: no FMU")
    return node.fmu


def resolve(ssd: SystemStructure, folder: Path, root: Optional[Path], parameter_set: Optional[ParameterSet],
            overrides: Sequence[str]) -> FlatSystem:
    # signal dictionaries become connector chains (ssp.signal_dictionary); then the structural stage
    # (ssp.structural): the structural parameters' values give the arrays their sizes, which every check
    # below then sees
    tree = resolve_signal_dictionaries(build_tree(ssd, folder, root), folder, root)
    tree = configure(tree, folder, root, parameter_set, _structural_overrides(tree, overrides))
    flat = flatten_connections(tree)
    values, warnings = collect_bindings(tree, folder, root, flat.feeds, parameter_set)
    for comp, fed in constant_values(tree, flat.feeds).items():  # a connection from a constant beats a binding
        values[comp].update(fed)
    for text in overrides:
        comp, var, value = parse_override(tree, text)
        values[comp][var] = value
    _check_ranges(tree, values, ssd.source_file)
    components = tuple(
        FlatComponent(node.path, _fmu(node).path, dict(values[node.path])) for node in tree.components
    )
    return FlatSystem(name=ssd.name, components=components, connections=flat.connections,
                      default_experiment=ssd.default_experiment or DefaultExperiment(),
                      source_file=ssd.source_file, warnings=tuple(warnings))


def _structural_overrides(tree: Tree, overrides: Sequence[str]) -> Tuple[Override, ...]:
    """The ``--set`` values of structural parameters, for the structural stage; the others (an array element
    ``x[4]`` may exist only once ``n`` is applied) are parsed, and any bad one reported, after it."""
    out = []
    for text in overrides:
        try:
            comp, var_name, value = parse_override(tree, text)
        except OptionError:
            continue
        var = tree.fmu_variable(comp, var_name)
        if var is not None and var.causality is Causality.STRUCTURAL_PARAMETER:
            out.append((comp, var_name, value))
    return tuple(out)


def _check_ranges(tree: Tree, values: Dict[str, Dict[str, ScalarValue]], source: Optional[Path]) -> None:
    """Every bound start value inside the FMU's declared [min, max]: a bad value is bad input, caught before any
    FMU is instantiated (FMI 2.0 leaves a start value out of range undefined; ours refuse it at initialization)."""
    problems = []
    for comp, bound in values.items():
        for var_name, value in bound.items():
            var = tree.fmu_variable(comp, var_name)
            problem = var.out_of_range(value) if var is not None else None
            if problem:
                problems.append(f"{comp}.{var_name} = {value!r} is {problem}")
    if problems:
        raise SspError(f"{source or 'system'}: parameter binding out of range: " + "; ".join(problems))


def load_system(path: Union[str, Path], *, variant: Optional[str] = None, parameter_set: Optional[str] = None,
                overrides: Sequence[str] = ()) -> FlatSystem:
    """Read, check and resolve an SSP system (see :mod:`cargo_cosim.ssp`)."""
    folder, default, root = locate(path)
    ssd_path = _variant(folder, default, variant, Path(path))
    ssd = read_ssd(ssd_path)
    pset = _parameter_set(folder, parameter_set, Path(path))
    return resolve(ssd, folder, root, pset, overrides)

