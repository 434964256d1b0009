"""The stepping loops (Jacobi, Gauss-Seidel), compiled once per run from the exchange plan.

The per-step cost of the loop is benchmarked against a bare loop of the same FMI calls (issue 5: at most 1.15x),
so the loop is generated as straight-line Python for the plan at hand -- every bound call, every copy
``in_c[i] = out_p[j] * factor + offset`` and every status check written out, with the buffers and calls bound as
closure variables -- instead of interpreting lists of tuples per step (which costs ~2 us per step on a
3-FMU system). The generated source is kept on the function (``loop.source``) for inspection; it contains only
names and numeric literals made here (``repr`` of floats, indices), never text from the system or the user.

Per step and component the plan is reduced beforehand to at most one set call, one doStep, one get call (several
FMI types are folded into one callable only when a component has them) and an optional ``special`` callable for
Integer/Boolean/String and extrapolated copies. A status above warning raises :class:`CallFailed`.

Late record reads (:mod:`cargo_cosim.master.exchange`): at an output point a component whose recorded outputs
depend on inputs that are stale at its coupling read gets those inputs set to the sources' values of that time
(exactly, no extrapolation estimate) and then one more get of its recorded variables. Jacobi: right after its
regular set (which already holds those values), or, when it has extrapolated inputs, an extra exact set before
the late get and the regular (estimated) set. Gauss-Seidel: after every component has stepped, an exact set of
the component's inputs and the late get (its regular set of the next step overwrites them before it steps).
Extra FMI calls therefore happen at output points only, and only for such components.
"""

from __future__ import annotations

from typing import Callable, Dict, List, Optional, Sequence, Tuple

from .exchange import ComponentExchange
from .settings import TimeGrid


class CallFailed(Exception):
    """A bound call returned discard/error/fatal: which component, which call, which status, at which time."""

    def __init__(self, component: int, call: str, status: int, time_s: float) -> None:
        super().__init__(call)
        self.component, self.call, self.status, self.time_s = component, call, status, time_s


def _fold(calls: Sequence[Callable[[], int]]) -> Optional[Callable[[], int]]:
    """None for no call, the call itself for one, else one callable running all and returning the worst status."""
    if not calls:
        return None
    if len(calls) == 1:
        return calls[0]

    def all_calls() -> int:
        worst = 0
        for call in calls:
            status = call()
            worst = max(worst, status)
            if status > 1:
                break
        return worst

    return all_calls


def _special(plan: ComponentExchange) -> Optional[Callable[[], None]]:
    """The non-Real and extrapolated copies of one consumer as one callable (None when there are none)."""
    others, extrapolated = plan.other_copies, plan.extrapolated
    if not others and not extrapolated:
        return None

    def run() -> None:
        for dst, di, src, si, mapping in others:
            value = src[si]
            dst[di] = value if mapping is None else mapping.get(value, value)
        for op in extrapolated:
            op.run()

    return run


def _end_correction(plan: ComponentExchange) -> Tuple[Optional[Callable[[], None]], bool]:
    """For a consumer with extrapolated inputs whose outputs are read after doStep: set those inputs to their
    t_k+1 estimate. Returns (the callable or None, whether only the output points need it).

    Needed when a value read by the regular get depends (ModelStructure) on an extrapolated input: every step if
    it is a coupling value, only at output points if it is recorded only. Recorded values read late (after the
    exact inputs of the output point are set) never need it.
    """
    ops = plan.extrapolated
    if not ops:
        return None, False
    extrapolated_inputs = {op.target for op in ops}

    def depends(infos) -> bool:
        return any(info.depends_on is None or extrapolated_inputs & set(info.depends_on) for info in infos)

    coupling = [info for rs in plan.reads.values() for info in rs.infos[:rs.n_coupling]]
    recorded = [info for rs in plan.reads.values() if rs.get_late is None for info in rs.infos[rs.record_start:]]
    if depends(coupling):
        at_record_only = False
    elif depends(recorded):
        at_record_only = True
    else:
        return None, False  # no output read after doStep depends on an extrapolated input: nothing to fix

    def run() -> None:
        for op in ops:
            op.run_end()

    return run, at_record_only


class _Emitter:
    """Collects closure variables and source lines of the generated loop."""

    def __init__(self) -> None:
        self.ns: Dict[str, object] = {"CallFailed": CallFailed}
        self.lines: List[str] = []
        self._ids: Dict[int, str] = {}

    def name(self, obj: object, prefix: str) -> str:
        key = id(obj)
        if key not in self._ids:
            self._ids[key] = f"{prefix}{len(self._ids)}"
            self.ns[self._ids[key]] = obj
        return self._ids[key]

    def emit(self, indent: int, text: str) -> None:
        self.lines.append("    " * indent + text)

    def copies(self, indent: int, plan: ComponentExchange) -> None:
        for dst, di, src, si, factor, offset in plan.real_copies:
            expr = f"{self.name(src, 'buf')}[{int(si)}]"
            if factor != 1.0:
                expr += f" * {float(factor)!r}"
            if offset != 0.0:
                expr += f" + {float(offset)!r}"
            self.emit(indent, f"{self.name(dst, 'buf')}[{int(di)}] = {expr}")
        special = _special(plan)
        if special is not None:
            self.emit(indent, f"{self.name(special, 'special')}()")

    def call(self, indent: int, call: Callable, ci: int, what: str, when: str, args: str = "") -> None:
        self.emit(indent, f"st = {self.name(call, 'call')}({args})")
        self.emit(indent, f"if st > 1: raise CallFailed({ci}, {what!r}, st, {when})")

    def end_correction(self, indent: int, plan: ComponentExchange, ci: int, when: str) -> None:
        (fix, at_record_only), put = _end_correction(plan), _fold(plan.sets())
        if fix is not None and put is not None:
            if at_record_only:
                self.emit(indent, "if record:")
                indent += 1
            self.emit(indent, f"{self.name(fix, 'special')}()")
            self.call(indent, put, ci, "fmi2Set", when)

    def late(self, indent: int, plan: ComponentExchange, ci: int, exact_set: bool) -> None:
        """``if record:`` [exact copies and set], the late get(s) of the recorded values (nothing if none)."""
        late = _fold(plan.late_gets())
        if late is None:
            return
        self.emit(indent, "if record:")
        put = _fold(plan.sets())
        if exact_set and put is not None:
            self.emit(indent + 1, f"{self.name(plan.run_exact_copies, 'special')}()")
            self.call(indent + 1, put, ci, "fmi2Set", "t + hk")
        self.call(indent + 1, late, ci, "fmi2Get", "t + hk")

    def get(self, indent: int, plan: ComponentExchange, ci: int) -> None:
        plain, rec = _fold(plan.gets(False)), _fold(plan.gets(True))
        if plain is rec and plain is not None:
            self.call(indent, plain, ci, "fmi2Get", "t + hk")
        elif rec is not None:
            self.emit(indent, "if record:")
            self.call(indent + 1, rec, ci, "fmi2Get", "t + hk")
            if plain is not None:
                self.emit(indent, "else:")
                self.call(indent + 1, plain, ci, "fmi2Get", "t + hk")

    def build(self, body_indent_lines: List[str], record_pairs: Sequence) -> Callable:
        stores = [f"            {self.name(block, 'block')}[row] = {self.name(view, 'view')}"
                  for block, view in record_pairs]
        header = [
            "def make(" + ", ".join(self.ns) + "):",
            "    def loop(t0, h, n, h_last, row_steps, rows_done, on_row):",
            "        k = 0",
            "        for row in range(1, len(row_steps)):",
            "            k_end = row_steps[row]",
            "            while k < k_end:",
            "                t = t0 + k * h",
            "                hk = h if k != n - 1 else h_last",
            "                k += 1",
            "                record = k == k_end",
        ]
        footer = stores + [
            "            rows_done[0] = row + 1",
            "            if on_row is not None:",
            "                on_row(row)",
            "    return loop",
        ]
        source = "\n".join(header + ["    " * 4 + line for line in self.lines] + footer) + "\n"
        scope: Dict[str, object] = {}
        exec(compile(source, "<cargo_cosim.master generated loop>", "exec"), scope)  # noqa: S102 -- see module doc
        loop = scope["make"](**self.ns)
        loop.source = source  # type: ignore[attr-defined]
        return loop


def compile_loop(jacobi: bool, order: Sequence[int], plans: Sequence[ComponentExchange],
                 do_steps: Sequence[Callable], record_pairs: Sequence = ()) -> Callable:
    """The loop ``loop(t0, h, n, h_last, row_steps, rows_done, on_row)`` for this plan.

    Jacobi, per step: every doStep(t_k, h) (system order); every get; every consumer's copies and set (the inputs
    for t_k+1). Gauss-Seidel, per step, component by component in ``order``: copies and set from the latest
    producer values, doStep, get. ``record`` (the last step before an output row) selects the gets that also read
    the recorded variables; after it, ``block[row] = view`` for every (result block, numpy view of the recorded
    part of a read buffer) in ``record_pairs`` stores the row, and ``rows_done[0]`` counts the stored rows.
    Components whose recorded outputs depend on stale inputs read them late (module doc), before the row is stored.
    """
    em = _Emitter()
    if jacobi:
        for ci in range(len(plans)):
            em.call(0, do_steps[ci], ci, "fmi2DoStep", "t", "t, hk, 1")
        for ci, plan in enumerate(plans):
            em.end_correction(0, plan, ci, "t + hk")
        for ci, plan in enumerate(plans):
            em.get(0, plan, ci)
        for ci, plan in enumerate(plans):
            put = _fold(plan.sets())
            if plan.extrapolated:  # the regular set holds estimates: read late after an exact set, then set those
                em.late(0, plan, ci, exact_set=True)
            if put is not None:
                em.copies(0, plan)
                em.call(0, put, ci, "fmi2Set", "t + hk")
            if not plan.extrapolated:
                em.late(0, plan, ci, exact_set=False)
    else:
        for ci in order:
            plan = plans[ci]
            put = _fold(plan.sets())
            if put is not None:
                em.copies(0, plan)
                em.call(0, put, ci, "fmi2Set", "t")
            em.call(0, do_steps[ci], ci, "fmi2DoStep", "t", "t, hk, 1")
            em.end_correction(0, plan, ci, "t + hk")
            em.get(0, plan, ci)
        for ci in order:
            em.late(0, plans[ci], ci, exact_set=True)
    if not em.lines:
        em.emit(0, "pass")
    return em.build(em.lines, record_pairs)


def run_loop(loop: Callable, grid: TimeGrid, row_steps: Sequence[int], rows_done: List[int],
             on_row: Optional[Callable[[int], None]] = None) -> None:
    """Run a compiled loop over the whole grid (t_k = t_start + k h, the last step ending on t_stop)."""
    n = grid.n_steps
    loop(grid.start_time_s, grid.step_size_s, n, grid.stop_time_s - grid.time(n - 1), row_steps, rows_done, on_row)
