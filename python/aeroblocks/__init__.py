"""aeroblocks from Python: load, edit, validate and run block diagrams; results as numpy arrays.

    import aeroblocks
    d = aeroblocks.load("diagrams/bact_digital_pi.json")
    d.set("V_factor", 0.9)                 # as --set V_factor=0.9 (the file is not changed)
    r = d.run()
    r["theta"], r.units["theta"]           # numpy array, "rad"
    lin = d.linearize(about="equilibrium", discrete="hold")   # lin["A"] ...
    fl = aeroblocks.load("diagrams/bact_open_loop.json").flutter("V", numpy.arange(20, 160, 0.25))

Bad input raises aeroblocks.InputError (a ValueError), a run that fails aeroblocks.RunError
(a RuntimeError), with the messages the command line prints. See docs/python.md.
"""

import numpy as _np

from ._aeroblocks import InputError, RunError, Stats, block_types
from . import _aeroblocks

__all__ = ["load", "from_json", "read_h5", "Diagram", "Result", "InputError", "RunError", "Stats", "block_types"]


class Result:
    """One run's recorded signals: `columns` (t first), `data` (rows x columns), `units`."""

    def __init__(self, raw):
        self.columns = list(raw.columns)
        self.data = raw.data
        self.units = dict(zip(raw.columns, raw.units))
        self.stats = raw.stats
        self._index = {name: i for i, name in enumerate(self.columns)}

    def __getitem__(self, name):
        try:
            return self.data[:, self._index[name]]
        except KeyError:
            raise KeyError(f"no recorded column {name!r}; columns: {', '.join(self.columns)}") from None

    def __contains__(self, name):
        return name in self._index

    def __len__(self):
        return self.data.shape[0]

    @property
    def t(self):
        return self.data[:, 0]

    def to_dict(self):
        """{column: array}"""
        return {name: self.data[:, i] for i, name in enumerate(self.columns)}

    def __repr__(self):
        return f"<aeroblocks.Result {len(self)} rows: {', '.join(self.columns)}>"


class Diagram:
    """A diagram document with overrides (the command line's --set) applied at every run."""

    def __init__(self, raw):
        self._d = raw

    name = property(lambda self: self._d.name)
    file = property(lambda self: self._d.file)
    parameters = property(lambda self: self._d.parameters, doc="diagram parameters after the overrides")
    overrides = property(lambda self: self._d.overrides)

    def set(self, name=None, value=None, **more):
        """set("V_factor", 0.9), set("pi.kp", [-5, -6]), set("time.stop", 2) or set(V_factor=0.9);
        several at once are checked together (set(**{"solver.method": "rk4", "solver.step": 1e-3}))."""
        values = ([(name, value)] if name is not None else []) + list(more.items())
        self._d.set_many(values)
        return self

    def unset(self, name):
        self._d.unset(name)
        return self

    def validate(self):
        """Compiles the diagram; raises InputError naming the file, block and field."""
        self._d.validate()

    def blocks(self):
        """[(id, type)] of the flat diagram (superblocks flattened: ids are paths)."""
        return self._d.blocks()

    def run(self, **overrides):
        """Runs the diagram (keyword overrides for this run only: run(V_factor=1.1)); a Result."""
        return Result(self._d.run(overrides))

    def linearize(self, inputs=(), outputs=(), about="initial", discrete="refuse", **overrides):
        """A, B, C, D (numpy) with state, input and output names, about "initial" or "equilibrium"."""
        return self._d.linearize(list(inputs), list(outputs), about, discrete, overrides)

    def flutter(self, parameter, values, **overrides):
        """Eigenvalues (modes x values, complex), damping g, frequency (Hz) and the crossings along
        a sweep of `parameter`; "flutter_value" is the first flutter speed or None."""
        return self._d.flutter(parameter, [float(v) for v in _np.asarray(values, dtype=float).ravel()], overrides)

    def to_json(self):
        return self._d.to_json()

    def __repr__(self):
        return f"<aeroblocks.Diagram {self.name!r} ({self.file})>"


def read_h5(path):
    """A results file of `aeroblocks run --out run.h5`: a Result whose `context` holds the
    run's program, diagram, diagram_fnv1a64, overrides, solver, ok and error."""
    if not hasattr(_aeroblocks, "_read_h5"):
        raise RunError("this aeroblocks was built without HDF5 (Debian libhdf5-dev)")
    raw, context = _aeroblocks._read_h5(str(path))
    result = Result(raw)
    result.context = dict(context)
    return result


def load(path):
    """Reads a diagram file (InputError on a missing file or bad JSON)."""
    return Diagram(_aeroblocks._Diagram.load(str(path)))


def from_json(text, file="<memory>"):
    """A diagram from JSON text (relative paths in it resolve beside `file`)."""
    return Diagram(_aeroblocks._Diagram.from_json(text, str(file)))
