"""The training tasks from Python: rmsim.task (a Flight scored as the page scores it),
Simulation.inject, and rmsim.gym.TaskEnv checked by gymnasium's own check_env; the
reference flights flown through both score what `rmsim task --replay` scores."""

from __future__ import annotations

import json

import numpy as np
import pytest

import rmsim
from rmsim import _core

from conftest import REPO, cli

gym_env_checker = pytest.importorskip("gymnasium.utils.env_checker")
import rmsim.gym  # noqa: E402  (after the skip: the [gym] extra)

PERIOD = 0.00875


def replay_score(name: str) -> float:
    o = cli("task", f"assets/tasks/{name}.json", "--replay", f"assets/tasks/{name}.flight.json", "--json")
    assert o.returncode == 0, o.stderr
    return json.loads(o.stdout)["score"]


def operator_commands(name: str):
    """The reference flight's hand-controller commands as (sample, command), in order."""
    events = _core.task_reference(name)["events"]
    out = []
    for e in events:
        if e["action"]["kind"] == "operator":
            out.append((round(e["at"] / PERIOD), e["action"]["command"]))
    return out


def test_every_bundled_task_is_there():
    assert rmsim.task_names() == ["joints", "berth", "waypoints", "keep_out", "fast", "drive_lost", "joint_lock"]
    with pytest.raises(KeyError, match='no bundled task "nope"'):
        rmsim.task("nope")


@pytest.mark.parametrize("name", ["berth", "joints", "drive_lost"])
def test_a_reference_flight_flown_from_python_scores_as_the_replay(name):
    reference = _core.task_reference(name)
    assert reference["score"] == pytest.approx(replay_score(name), abs=1e-9)
    flight = rmsim.task(name)
    commands = operator_commands(name)
    sample = 0
    while flight.state == "flying":
        for _, command in [c for c in commands if c[0] == sample]:
            flight.command(command["rates"], command["mode"], command["profile"])
        flight.step(1)
        sample += 1
    assert flight.state == reference["state"]
    assert flight.score == reference["score"], (flight.sheet, reference["score"])


def test_a_task_as_a_dict_and_bad_input():
    task = json.loads((REPO / "assets/tasks/berth.json").read_text())
    flight = rmsim.task(task)
    assert flight.state == "flying" and flight.time == 0.0 and flight.time_limit > 0
    assert flight.step(10) == 10 and flight.time == pytest.approx(10 * PERIOD)
    with pytest.raises(ValueError, match="operator command"):
        flight.command([0.0, 0.0, 0.0], "sideways")
    task["goal"]["tolerance"] = [-1.0, 0.05, 0.05]
    with pytest.raises(ValueError, match="task"):
        rmsim.task(task)


def test_inject_a_fault():
    sim = rmsim.Simulation(rmsim.scenarios.load("fig13"))
    sim.inject({"kind": "drive_lost", "joint": 0})
    sim.step(200)
    torque = sim.telemetry["tau1"]
    assert torque == 0.0
    with pytest.raises(ValueError, match="fault"):
        sim.inject({"kind": "drive_lost", "joint": 7})
    with pytest.raises(ValueError, match="fault"):
        sim.inject({"kind": "melted"})


@pytest.mark.parametrize("name", rmsim.task_names())
def test_every_task_passes_gymnasiums_check_env(name):
    env = rmsim.gym.TaskEnv(name)
    gym_env_checker.check_env(env, skip_render_check=True)


def test_the_environment_flies_the_reference_to_its_score():
    # The berth's reference flight as actions: each command's rates held from its sample on
    # (the environment ramps to them over 0.5 s, as the reference's commands do).
    name = "berth"
    env = rmsim.gym.TaskEnv(name)
    obs, info = env.reset(seed=3)
    assert obs.shape == (len(rmsim.gym.OBSERVATION),) and info["state"] == "flying"
    changes = {s: c["rates"] for s, c in operator_commands(name) if c["profile"].get("kind") == "ramp"}
    rates = [0.0, 0.0, 0.0]
    total, steps, terminated, truncated = 0.0, 0, False, False
    while not (terminated or truncated):
        rates = changes.get(steps, rates)
        obs, reward, terminated, truncated, info = env.step(np.array(rates))
        total += reward
        steps += 1
    assert info["state"] == "passed" and terminated and not truncated
    assert total == pytest.approx(_core.task_reference(name)["score"], abs=1e-9)
    # Deterministic: the same actions give the same episode.
    env.reset(seed=4)
    first = env.step(np.array(changes[min(changes)]))[0]
    env.reset()
    assert np.array_equal(env.step(np.array(changes[min(changes)]))[0], first)


def test_the_observation_holds_the_way_to_the_goal():
    goal = slice(rmsim.gym.OBSERVATION.index("to_goal_1"), None)
    # A pose: the berthing pose less the pose (the brief's 0.30 m in -x, 0.20 m in +y).
    obs, _ = rmsim.gym.TaskEnv("berth").reset()
    berth = rmsim.task("berth").task["goal"]
    assert np.array_equal(obs[goal], np.array(berth["target"]) - obs[0:3])
    assert obs[goal][1:] == pytest.approx([-0.30, 0.20], abs=1e-3)
    # Joints: the target link angles less the link angles.
    obs, _ = rmsim.gym.TaskEnv("joints").reset()
    joints = rmsim.task("joints").task["goal"]
    wanted = [0.0 if t is None else t - q for t, q in zip(joints["target"], obs[6:9])]
    assert None in joints["target"] and np.array_equal(obs[goal], np.array(wanted))
    # Waypoints: x and y to the first waypoint, none reached yet.
    env = rmsim.gym.TaskEnv("waypoints")
    obs, _ = env.reset()
    first = rmsim.task("waypoints").task["goal"]["points"][0]
    assert np.array_equal(obs[goal], np.array([0.0, first[0] - obs[1], first[1] - obs[2]]))
    assert env.observation_space.contains(obs)


def test_time_out_truncates_and_the_action_is_clipped():
    env = rmsim.gym.TaskEnv("berth", action_repeat=400)
    env.reset()
    truncated = terminated = False
    while not (terminated or truncated):
        _, reward, terminated, truncated, info = env.step(np.zeros(3))
    assert truncated and not terminated and info["state"] == "timed_out" and reward == 0.0
    with pytest.raises(rmsim.InputError, match="action_repeat"):
        rmsim.gym.TaskEnv("berth", action_repeat=0)
    # Past the rate limits the hand controller is at its stop: the same flight.
    a, b = rmsim.gym.TaskEnv("berth"), rmsim.gym.TaskEnv("berth")
    a.reset()
    b.reset()
    high = a.action_space.high
    for _ in range(50):
        assert np.array_equal(a.step(high * 5.0)[0], b.step(high)[0])
    for bad in ([0.0], [0.0, np.nan, 0.0], [[0.0, 0.0, 0.0, 0.0]]):
        with pytest.raises(rmsim.InputError, match="three finite rates"):
            a.step(np.array(bad))
