"""A PettingZoo-style parallel environment over a forage mission.

Each robot is an agent ("robot_0", "robot_1", ...). Every `step` applies one
action per agent and runs the mission for `decision_s` simulated seconds:

- **action**: which kind of task to pursue -- an integer k in 0..K-1 (take
  the nearest visible puck of kind k) or K (the nearest visible puck of any
  kind, MaxPriority's rule). It is used whenever the robot chooses a puck
  during the step (through `allocation.strategy = "python"`); a robot that
  sees no puck of that kind keeps looking.
- **observation**: what the robot perceives, as a float32 vector of
  length 6 + 3K: its position (scaled to 0..1 over the arena), cos and sin
  of its heading, whether it carries a puck, whether it is alive, the kind
  it carries (one-hot, K), and per kind the number of pucks it perceives
  and may take (K) -- within its sensor range and field of view, not
  hidden by an obstacle or a claim it hears of: `Simulation.perceived()`,
  the candidates its next decision would get -- and the distance to the
  nearest one over the sensor range (K; 1 when it sees none).
- **reward**: pucks the robot delivered during the step.

The episode ends when the mission does: `terminations` are true when it
ended by itself (everything delivered, no robot left, stalled) and
`truncations` when it ran out of `max_time`. The API is PettingZoo's
`ParallelEnv` (`reset(seed) -> (observations, infos)`, `step(actions) ->
(observations, rewards, terminations, truncations, infos)`, `agents`,
`possible_agents`, `observation_space(agent)`, `action_space(agent)`);
the class derives from `pettingzoo.ParallelEnv` when pettingzoo is
installed, and the spaces are gymnasium spaces when gymnasium is, else
plain dicts describing them. Neither is required.

- **state**: `state()` is the global view for centralised training: every
  agent's observation, robot after robot, then the fraction of each kind's
  pucks still in the arena and of `max_time` elapsed (`state_space()`).
- **render**: `ForagingEnv(render_mode="rgb_array").render()` returns the
  arena now as an (H, W, 3) uint8 array drawn by forage's renderer (the
  images of `forage snapshot`, with time, deliveries and a scale bar).
"""

import numpy as np

from . import PUCK_STATES, Scenario, Simulation

try:  # optional: the real base class when pettingzoo is installed
    from pettingzoo import ParallelEnv as _Base
except ImportError:  # pragma: no cover - depends on the environment
    _Base = object


class _Chooser:
    """The allocator the environment installs: the nearest candidate of the
    kind each robot's current action names."""

    def __init__(self, kinds):
        self.kinds = kinds
        self.actions = {}

    def choose(self, robot, candidates):
        a = self.actions.get(robot["id"], self.kinds)
        best = None
        for i, c in enumerate(candidates):
            if a != self.kinds and c["kind"] != a:
                continue
            if best is None or (c["distance"], c["puck"]) < (candidates[best]["distance"], candidates[best]["puck"]):
                best = i
        return best


class ForagingEnv(_Base):
    metadata = {"name": "forage_foraging_v0", "render_modes": ["rgb_array"]}

    def __init__(self, scenario="e4-homogeneous", decision_s=1.0, seed=None, render_mode=None, render_width=640):
        scenario = Scenario._resolve(scenario)
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        self.render_mode = render_mode
        self.render_width = int(render_width)
        if scenario.strategy not in ("python", "max_priority"):
            raise ValueError(
                f"ForagingEnv chooses pucks itself; the scenario's allocation.strategy is {scenario.strategy!r} "
                "(use max_priority or python)"
            )
        self.scenario = scenario.with_overrides({"allocation.strategy": "python"})
        if not decision_s > 0:
            raise ValueError(f"decision_s must be > 0, got {decision_s!r}")
        self.decision_s = float(decision_s)
        self._seed = seed
        self.simulation = None
        self.kinds = list(self.scenario.kinds)
        probe = Simulation(self.scenario, allocator=_Chooser(len(self.kinds)))
        n = len(probe.robots()["id"])
        self.possible_agents = [f"robot_{i}" for i in range(n)]
        self.agents = []
        self._spaces = {}
        self._steps_per_action = max(1, round(self.decision_s / probe.dt))
        self._max_time = probe.max_time

    # Spaces -------------------------------------------------------------

    @property
    def observation_size(self):
        return 6 + 3 * len(self.kinds)

    def observation_space(self, agent):
        """The same object on every call (PettingZoo's API test asks so)."""
        if "obs" not in self._spaces:
            self._spaces["obs"] = self._observation_space()
        return self._spaces["obs"]

    def action_space(self, agent):
        if "action" not in self._spaces:
            self._spaces["action"] = self._action_space()
        return self._spaces["action"]

    def _observation_space(self):
        k = len(self.kinds)
        low = np.array([0, 0, -1, -1, 0, 0] + [0] * k + [0] * k + [0] * k, dtype=np.float32)
        high = np.array([1, 1, 1, 1, 1, 1] + [1] * k + [np.inf] * k + [1] * k, dtype=np.float32)
        try:
            from gymnasium import spaces
        except ImportError:
            return {"type": "box", "shape": (self.observation_size,), "low": low, "high": high, "dtype": "float32"}
        return spaces.Box(low, high, dtype=np.float32)

    def _action_space(self):
        n = len(self.kinds) + 1
        try:
            from gymnasium import spaces
        except ImportError:
            return {"type": "discrete", "n": n, "meaning": [f"pursue {k}" for k in self.kinds] + ["pursue any kind"]}
        return spaces.Discrete(n)

    # Episode ------------------------------------------------------------

    def reset(self, seed=None, options=None):
        if seed is not None:
            self._seed = seed
        self._chooser = _Chooser(len(self.kinds))
        self.simulation = Simulation(self.scenario, seed=self._seed, allocator=self._chooser)
        self.agents = list(self.possible_agents)
        self._delivered = np.zeros(len(self.possible_agents), dtype=np.int64)
        return self._observe(), {a: {} for a in self.agents}

    def step(self, actions):
        if self.simulation is None:
            raise RuntimeError("call reset() before step()")
        if not self.agents:
            raise RuntimeError("the episode has ended; call reset()")
        n_actions = len(self.kinds) + 1
        for agent, a in actions.items():
            if agent not in self.agents:
                raise KeyError(f"{agent!r} is not an agent of this episode")
            a = int(a)
            if not 0 <= a < n_actions:
                raise ValueError(f"action for {agent} must be in 0..{n_actions - 1}, got {a}")
            self._chooser.actions[int(agent.rsplit("_", 1)[1])] = a
        self.simulation.step(self._steps_per_action)
        delivered = self.simulation.robots()["delivered"][: len(self.possible_agents)]
        gained = delivered - self._delivered
        self._delivered = delivered.copy()
        obs = self._observe()
        rewards = {a: float(gained[i]) for i, a in enumerate(self.possible_agents) if a in self.agents}
        done = self.simulation.done
        truncated = done and self.simulation.end_reason == "max_time"
        terms = {a: done and not truncated for a in self.agents}
        truncs = {a: truncated for a in self.agents}
        names = self.simulation.state_names
        state = self.simulation.robots()["state"]
        infos = {a: {"state": names[state[i]]} for i, a in enumerate(self.possible_agents) if a in self.agents}
        if done:
            self.agents = []
        return obs, rewards, terms, truncs, infos

    def _observe(self):
        sim = self.simulation
        r, p = sim.robots(), sim.pucks()
        n, k = len(self.possible_agents), len(self.kinds)
        x0, y0, x1, y1 = sim.arena
        rng = sim.sensing[0]
        obs = np.zeros((n, self.observation_size), dtype=np.float32)
        rx, ry, h = r["x"][:n], r["y"][:n], r["heading"][:n]
        obs[:, 0] = (rx - x0) / max(x1 - x0, 1e-9)
        obs[:, 1] = (ry - y0) / max(y1 - y0, 1e-9)
        obs[:, 2] = np.cos(h)
        obs[:, 3] = np.sin(h)
        carrying = r["carrying"][:n]
        obs[:, 4] = carrying >= 0
        obs[:, 5] = r["alive"][:n]
        held = np.flatnonzero(carrying >= 0)
        obs[held, 6 + p["kind"][carrying[held]]] = 1.0
        # What each robot perceives: the candidates its next decision gets.
        seen = sim.perceived()
        mine = seen["robot"] < n
        who, kind, dist = seen["robot"][mine], seen["kind"][mine], seen["distance"][mine]
        counts = np.zeros((n, k))
        np.add.at(counts, (who, kind), 1)
        obs[:, 6 + k : 6 + 2 * k] = counts
        nearest = np.full((n, k), np.inf)
        np.minimum.at(nearest, (who, kind), dist)
        obs[:, 6 + 2 * k :] = np.where(np.isfinite(nearest), np.minimum(nearest / rng, 1.0), 1.0)
        return {a: obs[i] for i, a in enumerate(self.possible_agents)}

    def state_space(self):
        """The space of `state()`: the agents' observations, then the
        fraction of each kind's pucks left and of `max_time` elapsed."""
        if "state" not in self._spaces:
            obs = self.observation_space(None)
            n, k = len(self.possible_agents), len(self.kinds)
            low = np.concatenate([np.tile(_low(obs), n), np.zeros(k + 1, dtype=np.float32)])
            high = np.concatenate([np.tile(_high(obs), n), np.ones(k + 1, dtype=np.float32)])
            try:
                from gymnasium import spaces
            except ImportError:
                self._spaces["state"] = {"type": "box", "shape": low.shape, "low": low, "high": high, "dtype": "float32"}
            else:
                self._spaces["state"] = spaces.Box(low, high, dtype=np.float32)
        return self._spaces["state"]

    def state(self):
        """The global state as a float32 vector (see `state_space()`)."""
        if self.simulation is None:
            raise RuntimeError("call reset() before state()")
        obs = self._observe()
        sim = self.simulation
        kinds = sim.pucks()["kind"]
        undelivered = sim.pucks()["state"] != PUCK_STATES.index("delivered")
        k = len(self.kinds)
        total = np.bincount(kinds, minlength=k)
        left = np.bincount(kinds[undelivered], minlength=k)
        frac = np.where(total > 0, left / np.maximum(total, 1), 0.0)
        elapsed = min(sim.time / self._max_time, 1.0) if self._max_time > 0 else 0.0
        parts = [obs[a] for a in self.possible_agents] + [frac.astype(np.float32), np.array([elapsed], dtype=np.float32)]
        return np.concatenate(parts).astype(np.float32)

    def render(self):
        """With render_mode "rgb_array": the arena now, (H, W, 3) uint8."""
        if self.render_mode is None:
            return None
        if self.simulation is None:
            raise RuntimeError("call reset() before render()")
        return self.simulation.image(width=self.render_width)

    def close(self):
        self.simulation = None


def _low(space):
    return space["low"] if isinstance(space, dict) else space.low


def _high(space):
    return space["high"] if isinstance(space, dict) else space.high
