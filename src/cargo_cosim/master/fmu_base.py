"""What the FMI 2.0 and FMI 3.0 component adapters share: opening the FMU, the life-cycle wrappers, FMU state.

:class:`~cargo_cosim.master.fmu2.Fmu2Component` and :class:`~cargo_cosim.master.fmu3.Fmu3Component` differ in
the value types, the logger, instantiation and ``doStep`` (their module docs). Everything else is the same call
through FMPy's slave object (``fmpy.fmi2.FMU2Slave`` / ``fmpy.fmi3.FMU3Slave``, which raise on a status above
warning) with the failure turned into one :class:`~cargo_cosim.errors.SimulationError` naming the component, the
FMI function of the FMU's version (``fmi2Terminate`` / ``fmi3Terminate``) and the FMU's last message.

FMU state (FMI 2.0.4 section 2.1.8, FMI 3.0.2 section 2.2.6.5): ``fmi2GetFMUstate``/``fmi3GetFMUState`` copy the
FMU's whole state into an opaque handle that ``set_state`` restores and ``free_state`` releases; where the FMU
declares ``canSerializeFMUState`` the handle serializes into bytes and back. Both need the capability flag in the
FMU's ``<CoSimulation>`` element (``canGetAndSetFMUState``, ``canSerializeFMUState``): without it the call is
refused before the FMU sees it, naming the flag.
"""

from __future__ import annotations

import ctypes
import sys
from pathlib import Path
from typing import Any, Dict, List, Optional, Sequence

from ..errors import SimulationError, SspError
from ..ssp.fmuinfo import model_description
from .component import Status
from .fmu_cache import unpacked_fmu

__all__ = ["FmuComponentBase", "FmuState"]

_STATUS_LABELS = {2: "discard", 3: "error", 4: "fatal"}


class FmuState:
    """An FMU state handle (``fmi2FMUstate`` / ``fmi3FMUState``) of one component instance; opaque to the master.

    Valid until :meth:`FmuComponentBase.free_state` or until the instance is freed (the FMU owns the memory)."""

    __slots__ = ("handle", "owner")

    def __init__(self, handle: ctypes.c_void_p, owner: str) -> None:
        self.handle = handle
        self.owner = owner


class FmuComponentBase:
    """Opening an FMU of one FMI version and the life cycle common to the adapters (module doc).

    Subclasses set :attr:`fmi_version` ("2.0"/"3.0") and implement ``instantiate``, ``set_start_values``,
    ``setup_experiment``, ``enter_initialization_mode``, the bound calls and ``bind_do_step``.
    """

    fmi_version = ""  # the engine names the FMI functions of this version in its messages

    def __init__(self, name: str, fmu_path: Path, unpack_memo: Optional[Dict[Path, Path]] = None) -> None:
        self.name = name
        self.fmu_path = Path(fmu_path)
        self._folder = unpacked_fmu(self.fmu_path, unpack_memo)
        # the description the SSP resolver parsed (cached by file): one parse per FMU, shared read-only
        md = model_description(self.fmu_path)
        if md.fmiVersion != self.fmi_version:
            raise SspError(f"{self.fmu_path}: fmiVersion {md.fmiVersion!r} is not supported "
                           f"(expected {self.fmi_version!r})")
        if md.coSimulation is None:
            raise SspError(f"{self.fmu_path}: the FMU does not support co-simulation (no <CoSimulation>)")
        self.model_description: Any = md
        self._slave: Any = None
        self._instance: Any = None
        self._raw: Dict[str, Any] = {}
        self._terminated = False
        # set when a call returned fatal: no function of the FMU may be called after it (FMI 2.0.4 section 2.1.3,
        # FMI 3.0.2 section 2.2.3), so terminate, free and unload do nothing (pythonfmu3 0.3.4's binary releases
        # its Python objects at a fatal and again in fmi3FreeInstance: a later free crashes the process)
        self._fatal = False
        self.messages: List[str] = []

    @property
    def _prefix(self) -> str:
        """``fmi2`` or ``fmi3``: the prefix of this version's function names."""
        return "fmi" + self.fmi_version[0]

    # -- messages ---------------------------------------------------------------------------------------------
    def _fail(self, call: str, exc: BaseException) -> SimulationError:
        """One error naming the component, the FMI function, the status and the FMU's last message."""
        status = getattr(exc, "status", None)
        self._fatal = self._fatal or status == Status.FATAL
        label = _STATUS_LABELS.get(status, str(exc)) if isinstance(status, int) else str(exc)
        said = self.last_message()
        return SimulationError(f"component {self.name!r}: {call} failed ({label})" + (f": {said}" if said else ""))

    def _start_values_failed(self, names: Sequence[str], status: int) -> SimulationError:
        """One error naming the component, the variables whose start values the FMU refused, the status and the
        FMU's last message (which says why, e.g. a Reference FMU's "Expected nValues >= 2 but was 1.")."""
        self._fatal = self._fatal or status == Status.FATAL
        said = self.last_message()
        return SimulationError(f"component {self.name!r}: setting start values of {', '.join(names)} failed "
                               f"({_STATUS_LABELS.get(status, f'status {status}')})" + (f": {said}" if said else ""))

    def _keep_message(self, status: int, message: object) -> None:
        """Keep warnings and errors (the failure's message quotes the last one) and echo warnings and discards
        to stderr as they come; an error or fatal message reaches the user once, in the one line of the failed
        call it explains (:meth:`_fail`)."""
        if status >= Status.WARNING:
            text = message.decode("utf-8", "replace") if isinstance(message, bytes) else str(message)
            self.messages.append(text)
            del self.messages[:-20]
            if status < Status.ERROR:
                # our FMUs start their messages with the instance name already
                shown = text if text.startswith(f"{self.name}: ") else f"{self.name}: {text}"
                print(f"[{Status.label(status)}] {shown}", file=sys.stderr)

    def last_message(self) -> Optional[str]:
        """The FMU's last warning/error log message, if any, on one line: a message may span lines (pythonfmu3's
        binary logs a Python exception as its call, a line break and the exception), and the failure that quotes
        it is one line."""
        if not self.messages:
            return None
        return " ".join(line.strip() for line in self.messages[-1].splitlines() if line.strip())

    # -- life cycle -------------------------------------------------------------------------------------------
    def exit_initialization_mode(self) -> None:
        try:
            self._slave.exitInitializationMode()
        except Exception as exc:  # noqa: BLE001 -- FMPy raises FMICallException (or ctypes errors)
            raise self._fail(f"{self._prefix}ExitInitializationMode", exc) from None

    def terminate(self) -> None:
        if self._slave is not None and self._instance is not None and not self._terminated and not self._fatal:
            self._terminated = True
            try:
                self._slave.terminate()
            except Exception as exc:  # noqa: BLE001 -- as above
                raise self._fail(f"{self._prefix}Terminate", exc) from None

    def free(self) -> None:
        """fmi2FreeInstance / fmi3FreeInstance (not after a fatal status: see ``_fatal``). The shared library
        stays loaded until :meth:`unload`."""
        if self._slave is not None and self._instance is not None and not self._fatal:
            instance, self._instance = self._instance, None
            self._raw = {}
            self._free_instance(instance)

    def _free_instance(self, instance: Any) -> None:
        """The version's fmi2FreeInstance / fmi3FreeInstance (subclasses)."""
        raise NotImplementedError

    def unload(self) -> None:
        """Unload the shared library; the master calls it only after *every* instance of the run is freed
        (unloading one pythonfmu library while another pythonfmu FMU is still live crashes the process); an FMU
        that reported fatal keeps its instance, so its library stays loaded."""
        if self._fatal:
            return
        slave, self._slave = self._slave, None
        if slave is not None:
            slave.freeLibrary()

    @property
    def default_step_size_s(self) -> Optional[float]:
        """The FMU's ``DefaultExperiment stepSize`` [s], None when it declares none."""
        de = self.model_description.defaultExperiment
        step = getattr(de, "stepSize", None) if de is not None else None
        return None if step is None else float(step)

    # -- FMU state (module doc) -------------------------------------------------------------------------------
    @property
    def can_get_and_set_state(self) -> bool:
        """``canGetAndSetFMUState`` of the FMU's ``<CoSimulation>``."""
        return bool(getattr(self.model_description.coSimulation, "canGetAndSetFMUstate", False))

    @property
    def can_serialize_state(self) -> bool:
        """``canSerializeFMUState`` of the FMU's ``<CoSimulation>``."""
        return bool(getattr(self.model_description.coSimulation, "canSerializeFMUstate", False))

    def _state_call(self, what: str, flag_ok: bool, flag: str) -> str:
        """The FMI function name of ``what``, after checking the capability ``flag`` and a live instance."""
        call = f"{self._prefix}{what}"
        if not flag_ok:
            raise SimulationError(f"component {self.name!r} ({self.fmu_path.name}): {call} refused: the FMU does "
                                  f"not declare {flag}=\"true\"")
        if self._slave is None or self._instance is None:
            raise SimulationError(f"component {self.name!r}: {call} needs an instantiated FMU")
        return call

    def _state_name(self, name: str) -> str:
        """FMI 2.0 spells the state functions ``...FMUstate``, FMI 3.0 ``...FMUState``."""
        return name if self.fmi_version != "2.0" else name.replace("FMUState", "FMUstate")

    def get_state(self) -> FmuState:
        """A copy of the FMU's current state (``fmi2GetFMUstate`` / ``fmi3GetFMUState``)."""
        call = self._state_call(self._state_name("GetFMUState"), self.can_get_and_set_state, "canGetAndSetFMUState")
        try:
            return FmuState(self._slave.getFMUState(), self.name)
        except Exception as exc:  # noqa: BLE001 -- as above
            raise self._fail(call, exc) from None

    def _own(self, state: FmuState, call: str) -> None:
        if not isinstance(state, FmuState) or state.owner != self.name or not state.handle:
            raise SimulationError(f"component {self.name!r}: {call}: not a live FMU state of this component")

    def set_state(self, state: FmuState) -> None:
        """Restore ``state`` (``fmi2SetFMUstate`` / ``fmi3SetFMUState``)."""
        call = self._state_call(self._state_name("SetFMUState"), self.can_get_and_set_state, "canGetAndSetFMUState")
        self._own(state, call)
        try:
            self._slave.setFMUState(state.handle)
        except Exception as exc:  # noqa: BLE001 -- as above
            raise self._fail(call, exc) from None

    def free_state(self, state: FmuState) -> None:
        """Release ``state`` (``fmi2FreeFMUstate`` / ``fmi3FreeFMUState``); the handle is void afterwards."""
        call = self._state_call(self._state_name("FreeFMUState"), self.can_get_and_set_state,
                                "canGetAndSetFMUState")
        self._own(state, call)
        try:
            self._slave.freeFMUState(state.handle)
        except Exception as exc:  # noqa: BLE001 -- as above
            raise self._fail(call, exc) from None
        state.handle = ctypes.c_void_p(None)

    def serialize_state(self, state: FmuState) -> bytes:
        """``state`` as bytes (``...SerializedFMUStateSize`` then ``...SerializeFMUState``)."""
        call = self._state_call(self._state_name("SerializeFMUState"), self.can_serialize_state,
                                "canSerializeFMUState")
        self._own(state, call)
        try:
            return bytes(self._slave.serializeFMUState(state.handle))
        except Exception as exc:  # noqa: BLE001 -- as above
            raise self._fail(call, exc) from None

    def deserialize_state(self, data: bytes) -> FmuState:
        """A new state from bytes that :meth:`serialize_state` gave (``...DeserializeFMUState``; FMI 2.0 spells it
        ``fmi2DeSerializeFMUstate``)."""
        name = "DeSerializeFMUstate" if self.fmi_version == "2.0" else "DeserializeFMUState"
        call = self._state_call(name, self.can_serialize_state, "canSerializeFMUState")
        try:
            return FmuState(self._deserialize(bytes(data)), self.name)
        except Exception as exc:  # noqa: BLE001 -- as above
            raise self._fail(call, exc) from None

    def _deserialize(self, data: bytes) -> ctypes.c_void_p:
        """FMPy's deserializing call of the version (subclasses)."""
        raise NotImplementedError
