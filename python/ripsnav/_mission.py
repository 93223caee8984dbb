"""Mission and Summary: a mission stepped from Python over the C++ session."""
import json
import os

from ._ripsnav import _Mission


class Summary:
    """The fields of summary.json (status, steps, robots, ..., violations) as attributes, and
    as a dict in .fields. Equal to the run folder's summary.json when the mission has one."""

    def __init__(self, fields):
        self.fields = dict(fields)

    def __getattr__(self, key):
        try:
            return self.__dict__["fields"][key]
        except KeyError:
            raise AttributeError(key) from None

    def __eq__(self, other):
        return isinstance(other, Summary) and self.fields == other.fields

    def __repr__(self):
        return "Summary(status=%r, steps=%r, robots=%r)" % (
            self.fields.get("status"), self.fields.get("steps"), self.fields.get("robots"))


class Mission:
    """A mission of a Scenario, run in this process.

    mode: None (the scenario's), "centralized" or "decentralized". "dds" is refused with an
    InputError: its agents are processes; run `ripsnav run --mode dds` and read the folder with
    read_run(). out: a run folder to write (the same files as `ripsnav run --out`), else none.
    certify: the certificate after every step (a violation ends the mission `violation`).
    trajectory_every: as --trajectory-every. The network keywords of the decentralized mode:
    latency ("uniform:0.1:1.0"), loss, dup, consensus ("tree" | "flood").
    Scenario and mission warnings are issued as RuntimeWarning and kept in .warnings.
    A broken internal invariant (a bug) raises InternalError, a RuntimeError; the mission is then
    unusable: step(), run() and finish() raise RuntimeError and it writes no summary.json.
    """

    def __init__(self, scenario, *, mode=None, out=None, certify=True, trajectory_every=1,
                 latency="uniform:0.1:1.0", loss=0.0, dup=0.0, consensus="tree"):
        self._m = _Mission(scenario, mode, None if out is None else os.fspath(out), bool(certify),
                           int(trajectory_every), latency, float(loss), float(dup), consensus)

    def step(self):
        """Runs one step and returns its StepResult (recorded is False once the mission is over)."""
        return self._m.step()

    def run(self, max_steps=None, callback=None):
        """Steps to the end (or max_steps more steps), then ends the mission and returns its
        Summary. callback(step_result) sees every step; returning False stops the mission
        (status `interrupted`). Ctrl-C ends it `interrupted` (the run folder stays valid) and
        raises KeyboardInterrupt."""
        self._m.run(max_steps, callback)
        return self.summary()

    def finish(self):
        """Ends the mission where it stands (summary.json is written) and returns its Summary."""
        self._m.finish()
        return self.summary()

    def summary(self):
        """The Summary so far (final once the mission is finished)."""
        return Summary(json.loads(self._m.summary_json()))

    positions = property(lambda self: self._m.positions,
                         doc="Read-only float64 array (N, dim) by robot id (failed robots too).")
    active = property(lambda self: self._m.active, doc="Read-only bool array (N,): not failed.")
    status = property(lambda self: self._m.status,
                      doc="`running`, else the final status (reached, rendezvous, stalled, ...).")
    step_count = property(lambda self: self._m.step_count, doc="Steps recorded so far.")
    done = property(lambda self: self._m.done, doc="No further step will run.")
    dim = property(lambda self: self._m.dim, doc="2 or 3.")
    robots = property(lambda self: self._m.robots, doc="Robots by id, failed and inserted ones.")
    goal = property(lambda self: self._m.goal, doc="The current goal (goal events move it).")
    goal_radius = property(lambda self: self._m.goal_radius, doc="The goal region's radius in effect (auto resolved; see goal.region).")
    dir = property(lambda self: self._m.dir, doc="The run folder, or None.")
    scenario = property(lambda self: self._m.scenario, doc="The scenario as the mission runs it.")
    warnings = property(lambda self: list(self._m.warnings), doc="Every warning so far, one line each.")
