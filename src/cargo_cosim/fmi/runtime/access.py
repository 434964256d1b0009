"""fmi2Get*/fmi2Set* of the cargo-cosim FMUs: each value-reference tuple compiled once into an access plan.

pythonfmu's own ``get_real``/``set_real`` look each variable up, check its type and call one closure per value
on every call. :class:`ValueAccess` (a mixin of
:class:`~cargo_cosim.fmi.runtime.slave.CargoSlave`) compiles each (FMI type, value references) once: a get becomes
an ``operator.attrgetter`` of the attributes plus the lazy output groups to refresh first, a set one dict update.
Nothing raises (pythonfmu turns an exception into fmi2Fatal): an unknown value reference, a variable of another
type, setting an output or a calculated parameter, or a fixed parameter after initialization is logged with
fmi2Error naming the variable (the FMU's binary then returns fmi2Error), and the call changes nothing.

The methods here are what the FMU's binary (``fmi/binary/fmi2_python.c``, through the interface declared in
``binary_interface.py``) and pythonfmu's win64 library call.
"""

from __future__ import annotations

import abc
import functools
import operator
from typing import Any, Callable, List, Optional, Tuple

from pythonfmu.enums import Fmi2Causality, Fmi2Status, Fmi2Variability
from pythonfmu.variables import Boolean, Integer, Real

# value-reference tuples whose access plan is cached per instance and FMI type (a host uses a handful)
_MAX_PLANS = 64
_KINDS = ((Real, 0.0), (Integer, 0), (Boolean, False))  # binary_interface.KIND_* -> (FMI type, filler value)


def _remember(plans: dict, key: tuple, plan: Any) -> Any:
    if len(plans) >= _MAX_PLANS:
        plans.clear()
    plans[key] = plan
    return plan


class ReprOnce(abc.ABCMeta):
    """A class whose ``repr`` is computed once and then handed out as the same string object.

    pythonfmu 0.7's binary takes ``repr`` of every class in the model class's MRO at every fmi2Instantiate and
    never releases the strings (fmi/runtime/slave.py, _release_find_class_leak): the same object every time
    costs a reference count, not a new ~130-byte string per class and instance.
    """

    def __repr__(cls) -> str:
        cached = cls.__dict__.get("_repr_once")
        if cached is None or cached[0] is not cls:
            cached = (cls, super().__repr__())
            type.__setattr__(cls, "_repr_once", cached)
        return cached[1]


class ValueAccess(metaclass=ReprOnce):
    """The fmi2Get/fmi2Set methods of a CargoSlave. The host class provides ``vars``, ``log``, ``instance_name``,
    ``modelName``, ``update_outputs``, ``_invalidate_outputs`` and the bookkeeping ``_output_groups`` (lazy output
    -> group), ``_input_names``, ``_stale_groups``, ``_ready`` and ``_initialized``."""

    def _init_access(self) -> None:
        self._read_plans: dict = {}  # (FMI type, value references) -> access plan (see _read)
        self._write_plans: dict = {}  # the same for _write
        self._attribute_names: set = set()  # variables whose value is the attribute of the same name
        self._settable_attributes: set = set()  # variables set by assigning that attribute (see _write)

    def register_variable(self, var, nested: bool = True) -> None:
        # a variable without a getter of its own (pythonfmu reads the attribute) or with the lazy output getter
        # (refresh, then read the attribute) is the attribute of its name: _read/_write access it directly
        if "." not in var.name and (var.getter is None or var.name in self._output_groups):
            self._attribute_names.add(var.name)
        if "." not in var.name and (var.setter is None or var.name in self._input_names):
            self._settable_attributes.add(var.name)  # pythonfmu's setter or _input_setter: assign (+ invalidate)
        super().register_variable(var, nested)

    # ---------------------------------------------------------------- fmi2Get*/fmi2Set* (module doc)
    def get_real(self, vrs: List[int]) -> List[float]:
        return self._read(Real, vrs, 0.0)

    def get_integer(self, vrs: List[int]) -> List[int]:
        return self._read(Integer, vrs, 0)

    def get_boolean(self, vrs: List[int]) -> List[bool]:
        return self._read(Boolean, vrs, False)

    def set_real(self, vrs: List[int], values: List[float]) -> None:
        self._write(Real, vrs, values)

    def set_integer(self, vrs: List[int], values: List[int]) -> None:
        self._write(Integer, vrs, values)

    def set_boolean(self, vrs: List[int], values: List[bool]) -> None:
        self._write(Boolean, vrs, values)

    # The FMU binary (fmi/binary/fmi2_python.c) asks once per value-reference array for a callable bound to its
    # plan, so that a call skips the key and the lookup: ``fmi2_reader(kind, vrs)()`` returns the values,
    # ``fmi2_writer(kind, vrs)(values)`` sets them. None for a plan that is an error (the binary then calls
    # get_*/set_*, which log it on every call). kind: binary_interface.KIND_* (0 Real, 1 Integer, 2 Boolean).
    def fmi2_reader(self, kind: int, vrs: Tuple[int, ...]) -> Optional[Callable[[], List[Any]]]:
        fmi_type, filler = _KINDS[kind]
        plan = self._plan(self._read_plans, self._read_plan, fmi_type, vrs)
        return None if plan.__class__ is str else functools.partial(self._run_read, plan, fmi_type, len(vrs), filler)

    def fmi2_writer(self, kind: int, vrs: Tuple[int, ...]) -> Optional[Callable[[Tuple[Any, ...]], None]]:
        fmi_type, _ = _KINDS[kind]
        plan = self._plan(self._write_plans, self._write_plan, fmi_type, vrs)
        return None if plan.__class__ is str else functools.partial(self._run_write, plan, fmi_type)

    @staticmethod
    def _plan(plans: dict, compile_plan, kind: type, vrs) -> Any:
        key = (kind, tuple(vrs))
        plan = plans.get(key)
        return _remember(plans, key, compile_plan(kind, key[1])) if plan is None else plan

    def _read(self, kind: type, vrs: List[int], filler: Any) -> list:
        plan = self._plan(self._read_plans, self._read_plan, kind, vrs)
        if plan.__class__ is str:
            self.log(plan, Fmi2Status.error)
            return [filler] * len(vrs)
        return self._run_read(plan, kind, len(vrs), filler)

    def _run_read(self, plan: tuple, kind: type, n: int, filler: Any) -> list:
        groups, read, single = plan
        if groups and self._ready:
            stale = self._stale_groups
            for group in groups:
                if stale[group]:
                    stale[group] = False
                    try:
                        self.update_outputs(group)
                    except Exception as exc:  # noqa: BLE001 - see exit_initialization_mode
                        self.log(f"{self.instance_name}: computing the outputs failed: {type(exc).__name__}: "
                                 f"{exc}", Fmi2Status.error)
        try:
            return [read(self)] if single else list(read(self))
        except Exception as exc:  # noqa: BLE001 - see exit_initialization_mode
            self.log(f"{self.instance_name}: fmi2Get{kind.__name__} failed: {type(exc).__name__}: {exc}",
                     Fmi2Status.error)
            return [filler] * n

    def _write(self, kind: type, vrs: List[int], values: list) -> None:
        plan = self._plan(self._write_plans, self._write_plan, kind, vrs)
        if plan.__class__ is str:
            self.log(plan, Fmi2Status.error)
            return
        self._run_write(plan, kind, values)

    def _run_write(self, plan: tuple, kind: type, values) -> None:
        targets, touches_input, fixed = plan
        if fixed and self._initialized:
            name, value = next((n, v) for n, v in zip(targets, values) if n in fixed)
            self.log(f"{self.instance_name}: fmi2Set{kind.__name__} of {name} = {value!r} is not allowed after "
                     f"initialization: it is a fixed parameter (set it before fmi2ExitInitializationMode)",
                     Fmi2Status.error)
            return
        try:
            if targets.__class__ is tuple:  # every target a plain instance attribute: one dict update
                self.__dict__.update(zip(targets, values))
            else:
                for target, value in zip(targets, values):
                    if target.__class__ is str:
                        setattr(self, target, value)
                    else:
                        target(value)
        except Exception as exc:  # noqa: BLE001 - see exit_initialization_mode
            self.log(f"{self.instance_name}: fmi2Set{kind.__name__} failed: {type(exc).__name__}: {exc}",
                     Fmi2Status.error)
        if touches_input:
            self._invalidate_outputs()

    def _variable_of(self, kind: type, vr: int, call: str) -> Any:
        """The variable of value reference ``vr`` if it is of FMI type ``kind``, else the error message (str)."""
        var = self.vars.get(vr)
        if var is None or not isinstance(var, kind):
            what = "no variable" if var is None else f"{var.name}, not a {kind.__name__} variable"
            return f"{self.instance_name}: {call}: value reference {vr!r} is {what} of {self.modelName}"
        return var

    def _read_plan(self, kind: type, vrs: tuple) -> Any:
        """(lazy output groups to refresh, callable returning the values, whether it returns one value), or the
        error message."""
        names, groups, getters = [], [], []
        for vr in vrs:
            var = self._variable_of(kind, vr, f"fmi2Get{kind.__name__}")
            if isinstance(var, str):
                return var
            names.append(var.name)
            getters.append(var.getter)
            group = self._output_groups.get(var.name)
            if group is not None and group not in groups:
                groups.append(group)
        if all(name in self._attribute_names for name in names) and names:
            return tuple(groups), operator.attrgetter(*names), len(names) == 1
        return (), (lambda _self: [getter() for getter in getters]), False

    def _write_plan(self, kind: type, vrs: tuple) -> Any:
        """(per value: the attribute name or the setter -- a tuple when all are plain attributes, else a list --,
        whether an input is set, the fixed parameters among them), or the error message."""
        targets, touches_input, fixed = [], False, set()
        for vr in vrs:
            var = self._variable_of(kind, vr, f"fmi2Set{kind.__name__}")
            if isinstance(var, str):
                return var
            if var.causality not in (Fmi2Causality.parameter, Fmi2Causality.input) or var.setter is None:
                causality = var.causality.name if var.causality is not None else "local"
                return (f"{self.instance_name}: fmi2Set{kind.__name__} of {var.name} (value reference {vr}) is not "
                        f"allowed: it is a {causality} variable (only inputs and parameters can be set)")
            touches_input = touches_input or var.causality is Fmi2Causality.input
            if var.causality is Fmi2Causality.parameter and var.variability is Fmi2Variability.fixed:
                fixed.add(var.name)
            targets.append(var.name if var.name in self._settable_attributes else var.setter)
        # a tuple of names when each is an attribute in the instance dict that no class attribute (property,
        # descriptor) shadows: _write then assigns them all with one dict update; else a list, assigned one by one
        plain = all(t.__class__ is str and t in self.__dict__ and not hasattr(type(self), t) for t in targets)
        return (tuple(targets) if plain else list(targets)), touches_input, frozenset(fixed)
