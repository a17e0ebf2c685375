"""The training tasks as gymnasium environments (the ``[gym]`` extra)::

    import rmsim.gym
    env = rmsim.gym.TaskEnv("berth")
    obs, info = env.reset(seed=0)
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())

One step flies one 8.75 ms controller sample (``action_repeat`` samples if given) of the
task's flight, scored by the task's own monitor as the page scores a trainee
(:class:`rmsim._core.Flight`, the same loop as the page's runner and ``rmsim task``).

- **Action**: the hand controller, ``[θ̇, ẋ, ẏ]`` in rad/s and m/s (Cartesian tasks) or the
  three joint rates in rad/s (the ``joints`` task, single-joint mode), each within ± the
  rate limit in force (Table 4; loaded or unloaded as the task's payload). A changed action
  is commanded as the page's hand controller commands it: reached along a 0.5 s ramp.
- **Observation**: what a trainee's displays show, as float64: the end-effector pose
  ``[θ, x, y]`` (rad, m, m) and rates, the link angles and rates (rad, rad/s), the
  commanded rates after the rate limits, the time left of the task's limit (s), and the way
  to the goal the brief gives (``to_goal_1..3``: the target pose ``[θ, x, y]`` less the
  pose, the target link angles less the link angles for ``joints`` (0 for a joint the goal
  leaves free), ``[0, x, y]`` to the next
  waypoint for ``waypoints``, zero once all are reached).
- **Reward**: the task's score (0 to 100, ``docs/TRAINING.md``) at the step that passes
  the task, 0 at every other step, also when it fails or runs out of time.
- **terminated** when the task is passed or failed (a keep-out zone entered, or the run
  stopped); **truncated** when its time limit passes first.

The simulation is deterministic: ``reset(seed=...)`` seeds only :attr:`np_random` (for
an agent's use); every episode starts at the task's start.
"""

from __future__ import annotations

from typing import Any, Dict, List, Optional, Tuple

import numpy as np
import numpy.typing as npt

from rmsim import _core, errors

gymnasium = errors.require("gymnasium", "gym", "rmsim.gym")
spaces = errors.require("gymnasium.spaces", "gym", "rmsim.gym")

__all__ = ["TaskEnv", "OBSERVATION"]

#: The observation's entries, in order: telemetry columns, ``time_left`` (s) and the way to
#: the goal (``to_goal_1..3``, rad or m: see the module).
OBSERVATION = (
    "theta", "x", "y", "theta_dot", "x_dot", "y_dot",
    "ql1", "ql2", "ql3", "qld1", "qld2", "qld3",
    "theta_dot_ref", "x_dot_ref", "y_dot_ref", "time_left",
    "to_goal_1", "to_goal_2", "to_goal_3",
)  # fmt: skip

#: The telemetry columns of the observation.
_COLUMNS = OBSERVATION[:15]

#: The hand controller's ramp to a new deflection, as on the page.
RAMP = {"kind": "ramp", "time": 0.5}


class TaskEnv(gymnasium.Env):  # type: ignore[misc,name-defined]
    """A training task (a bundled task's name such as ``"berth"``, or a task dict) as a
    gymnasium environment; ``params`` as elsewhere in :mod:`rmsim` (a path or a dict)."""

    metadata: Dict[str, Any] = {"render_modes": []}

    def __init__(self, task: Any = "berth", params: Any = None, action_repeat: int = 1) -> None:
        if not isinstance(action_repeat, int) or action_repeat < 1:
            raise errors.InputError(f"action_repeat = {action_repeat!r}: a whole number of samples, at least 1")
        self._task, self._params, self.action_repeat = task, params, action_repeat
        flight = _core.Flight(task, params)
        spec = flight.task
        self.mode = "joint" if spec["goal"]["kind"] == "joints" else "cartesian"
        limits = flight.params["rate_limits"]["loaded" if spec["setup"]["payload"] else "unloaded"]
        if self.mode == "joint":
            high = np.full(3, limits["joint"])
        else:
            high = np.array([limits["theta_dot"], limits["x_dot"], limits["y_dot"]])
        self.action_space = spaces.Box(-high, high, dtype=np.float64)
        # Bounds no flight reaches: angles within ±4π, positions within ±20 m (the arm
        # reaches 16.5 m), rates within ±10 (the rate limits cap commands far below).
        # The way to the goal: twice those (a target and a pose each within them).
        angle, reach, rate = 4 * np.pi, 20.0, 10.0
        to_goal = [2 * angle] * 3 if self.mode == "joint" else [2 * angle, 2 * reach, 2 * reach]
        high_obs = np.array([angle, reach, reach] + [rate] * 3 + [angle] * 3 + [rate] * 6 + [flight.time_limit] + to_goal)
        low_obs = -high_obs
        low_obs[15] = 0.0
        self.observation_space = spaces.Box(low_obs, high_obs, dtype=np.float64)
        self._flight = flight
        self._rates: Optional[Tuple[float, ...]] = None

    def _to_goal(self, s: Dict[str, float]) -> List[float]:
        goal = self._flight.task["goal"]
        if goal["kind"] == "pose":
            return [float(t) - s[k] for t, k in zip(goal["target"], ("theta", "x", "y"))]
        if goal["kind"] == "joints":
            # A joint the goal leaves free (null) is on its target.
            return [0.0 if t is None else float(t) - s[k] for t, k in zip(goal["target"], ("ql1", "ql2", "ql3"))]
        reached = int(self._flight.sheet["waypoints"])
        if reached >= len(goal["points"]):
            return [0.0, 0.0, 0.0]
        px, py = goal["points"][reached]
        return [0.0, float(px) - s["x"], float(py) - s["y"]]

    def _observe(self) -> npt.NDArray[np.float64]:
        s = self._flight.telemetry
        left = max(self._flight.time_limit - self._flight.time, 0.0)
        return np.array([s[k] for k in _COLUMNS] + [left] + self._to_goal(s), dtype=np.float64)

    def _info(self) -> Dict[str, Any]:
        return {"score": self._flight.score, "state": self._flight.state, "sheet": self._flight.sheet}

    def reset(
        self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None
    ) -> Tuple[npt.NDArray[np.float64], Dict[str, Any]]:
        super().reset(seed=seed)
        self._flight = _core.Flight(self._task, self._params)
        self._rates = None
        return self._observe(), self._info()

    def step(self, action: Any) -> Tuple[npt.NDArray[np.float64], float, bool, bool, Dict[str, Any]]:
        given = np.asarray(action, dtype=np.float64).reshape(-1)
        if given.shape != (3,) or not np.all(np.isfinite(given)):
            raise errors.InputError(f"action: three finite rates, got {np.asarray(action).tolist()!r}")
        # Beyond the rate limits the hand controller is at its stop.
        rates = tuple(float(v) for v in np.clip(given, self.action_space.low, self.action_space.high))
        if rates != self._rates:
            self._flight.command(list(rates), self.mode, RAMP)
            self._rates = rates
        ended = self._flight.state != "flying"
        self._flight.step(self.action_repeat)
        state = self._flight.state
        # The score once, at the step that passes the task (none after the episode ended).
        reward = self._flight.score if state == "passed" and not ended else 0.0
        return self._observe(), reward, state in ("passed", "failed"), state == "timed_out", self._info()

