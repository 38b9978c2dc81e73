#!/usr/bin/python3
"""The Python baseline of bench/train: multi-agent DDPG self-play on the three-vehicle taper merge.

A CleanRL-style single file (cf. cleanrl/ddpg_continuous_action.py): plain torch modules,
torch.optim.Adam, a numpy replay buffer, soft target updates under torch.no_grad. It drives
SUMO through SUMO's own in-process `libsumo` Python module and mirrors `rampmerge train` for the
three_vehicle scene step for step:

- the scene, scenario distribution and SUMO options of configs/three_vehicle.toml (docs/model.md §3, 7);
- vehicles placed with Vehicle.add + moveTo + setSpeedMode 0 + setLaneChangeMode 0 +
  setPreviousSpeed; each step setSpeed(clip(v + a dt, 0, v_max)); changeLane into the traffic
  lane in the step the front reaches the goal; reset = remove all + one empty step + re-add;
- the state vectors of paper Table 1, merge-point and in-lane collisions, fault, rewards and
  episode ends (docs/model.md §5, 6);
- two DDPG learners (merge network for the ego, traffic network shared by the reactive traffic
  vehicles), 30-30 actor and critic, Adam 1e-3, gamma 0.9, tau 1e-3, replay 10,000, batch 32,
  critic target on reward * 1e-3, Gaussian noise sigma0 2.25 decaying x0.999995 per vehicle-step,
  one gradient update per controlled vehicle-step once the replay holds a batch.

Run with Debian's interpreter: /usr/bin/python3 bench/train/python_ddpg.py --episodes 400.
It prints one JSON object (episodes, env steps, wall time of the training loop, outcome counts).
"""

import argparse
import json
import math
import os
import random
import sys
import time
import tomllib

import numpy as np
import torch
import torch.nn as nn
import torch.nn.functional as F

import libsumo

# docs/model.md §2: step, action range, speed cap; docs/model.md §6: episode length, overlap tolerance, rewards
DT = 0.1
A_MIN, A_MAX = -5.0, 4.0
V_MAX = 40.0
MAX_STEPS = 300
TOL = 1e-6
GOAL_TOL = 1e-9
TIV_TOL = 1e-6
R_SUCCESS, R_AT_FAULT, R_NOT_AT_FAULT = 1e3, -1e5, -1e6

# docs/model.md §7 / configs/three_vehicle.toml defaults
HIDDEN = 30
LR = 1e-3
GAMMA = 0.9
TAU = 1e-3
BUFFER_SIZE = 10_000
BATCH_SIZE = 32
SIGMA0 = 2.25
SIGMA_DECAY = 0.999995
REWARD_SCALE = 1e-3

# training scenario ranges (docs/model.md §7)
L_RANGE = (10.0, 150.0)
D_RANGE = (-30.0, 30.0)
GAP_RANGE = (5.0, 100.0)
SPEED_RANGE = (20.0, 30.0)
LEN_RANGE = (4.5, 5.5)
TIV_RANGE = (0.5, 2.5)
MERGE_LEN = 5.0
POLICIES = ("constant", "random", "reactive")

# paper Table 1 ranges; a missing vehicle reads as gap 100 m, closing speed 0
GAP_R = (-2.5, 30.0)
CLOSE_R = (-10.0, 10.0)
GOAL_GAP_R = (-160.0, 150.0)
SPEED_R = (0.0, 40.0)
TIV_R = (0.0, 2.5)
TTG_R = (0.0, 3.0)
MISSING = (100.0, 0.0)

RAMP, TRAFFIC = 0, 1
EGO = 0  # slot of the ego; slots 1, 2 are the rear and front traffic vehicles


def scale(v, r):
    lo, hi = r
    c = lo if v < lo else (hi if v > hi else v)
    return 2.0 * (c - lo) / (hi - lo) - 1.0


# ---------------------------------------------------------------------------------------------
# DDPG (Lillicrap et al. 2016), CleanRL style


class Actor(nn.Module):
    def __init__(self, obs_dim):
        super().__init__()
        self.fc1 = nn.Linear(obs_dim, HIDDEN)
        self.fc2 = nn.Linear(HIDDEN, HIDDEN)
        self.fc_mu = nn.Linear(HIDDEN, 1)
        # final layer U[-3e-3, 3e-3] (Lillicrap et al. 2016, 7); hidden layers keep torch's
        # default, which is the paper's fan-in uniform bound for the weights
        nn.init.uniform_(self.fc_mu.weight, -3e-3, 3e-3)
        nn.init.uniform_(self.fc_mu.bias, -3e-3, 3e-3)

    def forward(self, x):
        x = F.relu(self.fc1(x))
        x = F.relu(self.fc2(x))
        return torch.tanh(self.fc_mu(x))  # u in [-1, 1]; a = A_MID + A_HALF * u


class QNetwork(nn.Module):
    def __init__(self, obs_dim):
        super().__init__()
        self.fc1 = nn.Linear(obs_dim + 1, HIDDEN)
        self.fc2 = nn.Linear(HIDDEN, HIDDEN)
        self.fc3 = nn.Linear(HIDDEN, 1)
        nn.init.uniform_(self.fc3.weight, -3e-3, 3e-3)
        nn.init.uniform_(self.fc3.bias, -3e-3, 3e-3)

    def forward(self, x, u):
        # the action enters the critic as u in [-1, 1], concatenated at the input
        x = torch.cat([x, u], 1)
        x = F.relu(self.fc1(x))
        x = F.relu(self.fc2(x))
        return self.fc3(x)


A_MID = 0.5 * (A_MAX + A_MIN)
A_HALF = 0.5 * (A_MAX - A_MIN)


class ReplayBuffer:
    """A numpy ring buffer; uniform sampling with replacement."""

    def __init__(self, obs_dim, rng):
        self.obs = np.zeros((BUFFER_SIZE, obs_dim), np.float32)
        self.next_obs = np.zeros((BUFFER_SIZE, obs_dim), np.float32)
        self.u = np.zeros((BUFFER_SIZE, 1), np.float32)
        self.r = np.zeros((BUFFER_SIZE, 1), np.float32)
        self.done = np.zeros((BUFFER_SIZE, 1), np.float32)
        self.pos = 0
        self.size = 0
        self.rng = rng

    def add(self, o, u, r, o2, d):
        i = self.pos
        self.obs[i] = o
        self.next_obs[i] = o2
        self.u[i, 0] = u
        self.r[i, 0] = r
        self.done[i, 0] = d
        self.pos = (i + 1) % BUFFER_SIZE
        self.size = min(self.size + 1, BUFFER_SIZE)

    def sample(self):
        idx = self.rng.integers(0, self.size, BATCH_SIZE)
        return (torch.from_numpy(self.obs[idx]), torch.from_numpy(self.u[idx]),
                torch.from_numpy(self.r[idx]), torch.from_numpy(self.next_obs[idx]),
                torch.from_numpy(self.done[idx]))


class Learner:
    """One DDPG network pair with its targets, optimizers, replay and exploration noise."""

    def __init__(self, obs_dim, seed, adam_foreach):
        torch.manual_seed(seed)
        self.actor = Actor(obs_dim)
        self.qf = QNetwork(obs_dim)
        self.actor_target = Actor(obs_dim)
        self.qf_target = QNetwork(obs_dim)
        self.actor_target.load_state_dict(self.actor.state_dict())
        self.qf_target.load_state_dict(self.qf.state_dict())
        self.actor_opt = torch.optim.Adam(self.actor.parameters(), lr=LR, foreach=adam_foreach)
        self.q_opt = torch.optim.Adam(self.qf.parameters(), lr=LR, foreach=adam_foreach)
        self.rng = np.random.default_rng(seed)
        self.rb = ReplayBuffer(obs_dim, self.rng)
        self.sigma = SIGMA0
        self.qf_params = list(self.qf.parameters())
        self.pairs = list(zip(self.actor.parameters(), self.actor_target.parameters())) + \
            list(zip(self.qf.parameters(), self.qf_target.parameters()))
        self.updates = 0
        self.qf_loss = self.actor_loss = None

    def explore(self, obs_rows):
        """Noisy actions for a batch of states (one per vehicle); sigma decays per vehicle."""
        with torch.no_grad():
            u = self.actor(torch.from_numpy(np.asarray(obs_rows, np.float32))).numpy()[:, 0]
        out = []
        for k in range(len(obs_rows)):
            a = A_MID + A_HALF * float(u[k]) + self.rng.normal(0.0, self.sigma)
            out.append(min(max(a, A_MIN), A_MAX))
            self.sigma *= SIGMA_DECAY
        return out

    def learn(self):
        if self.rb.size < BATCH_SIZE:
            return
        s, u, r, s2, d = self.rb.sample()
        with torch.no_grad():
            q_next = self.qf_target(s2, self.actor_target(s2))
            y = r * REWARD_SCALE + GAMMA * (1.0 - d) * q_next
        qf_loss = F.mse_loss(self.qf(s, u), y)
        self.q_opt.zero_grad(set_to_none=True)
        qf_loss.backward()
        self.q_opt.step()

        # the actor step through the updated critic; the critic's parameters are frozen for it,
        # as in Spinning Up's DDPG, so backward computes only what the actor needs
        for p in self.qf_params:
            p.requires_grad_(False)
        actor_loss = -self.qf(s, self.actor(s)).mean()
        self.actor_opt.zero_grad(set_to_none=True)
        actor_loss.backward()
        self.actor_opt.step()
        for p in self.qf_params:
            p.requires_grad_(True)

        # soft target updates: theta' <- tau theta + (1 - tau) theta'
        with torch.no_grad():
            for p, tp in self.pairs:
                tp.lerp_(p, TAU)
        self.updates += 1
        self.qf_loss, self.actor_loss = qf_loss.detach(), actor_loss.detach()  # reported at the end only


# ---------------------------------------------------------------------------------------------
# SUMO through libsumo


class Veh:
    __slots__ = ("slot", "merge", "lane", "x", "v", "length")

    def __init__(self, slot, merge, lane, x, v, length):
        self.slot, self.merge, self.lane, self.x, self.v, self.length = slot, merge, lane, x, v, length


def sumo_args(net_file, seed):
    return ["sumo", "--net-file", net_file, "--step-length", "0.1", "--seed", str(seed),
            "--step-method.ballistic", "true", "--no-step-log", "true", "--no-warnings", "true",
            "--duration-log.disable", "true", "--collision.action", "warn",
            "--collision.check-junctions", "true", "--collision.mingap-factor", "0",
            "--time-to-teleport", "-1"]


class Sumo:
    """Places, commands and reads the episode's vehicles; x is laid from the goal line outwards."""

    def __init__(self, net_dir, seed):
        with open(os.path.join(net_dir, "geometry.toml"), "rb") as f:
            g = tomllib.load(f)
        os.environ.setdefault("SUMO_HOME", "/usr/share/sumo")
        libsumo.start(sumo_args(os.path.join(net_dir, g["net"]), seed))
        self.veh = libsumo.vehicle

        # each lane's x at its start, both paths anchored at the goal line (x = 0)
        self.x_start, self.is_traffic = {}, {}
        for lanes, traffic, anchor in ((g["merge_lanes"], False, g["goal_lane"]),
                                       (g["traffic_lanes"], True, g["merge_target_lane"])):
            path = self.walk(lanes)
            off = dict(path)[anchor]
            for lane, s in path:
                self.x_start[lane] = s - off - g["goal_pos_m"]
                self.is_traffic[lane] = traffic
        self.target_index = int(g["merge_target_lane"].rsplit("_", 1)[1])

        edges = lambda lanes: list(dict.fromkeys(libsumo.lane.getEdgeID(l) for l in lanes))
        tl = g["traffic_lanes"]
        after_goal = tl[tl.index(g["merge_target_lane"]) + 1:]
        libsumo.route.add("merge", edges(g["merge_lanes"] + after_goal))
        libsumo.route.add("traffic", edges(tl))
        vt = libsumo.vehicletype
        vt.copy("DEFAULT_VEHTYPE", "car")
        vt.setLength("car", 5.0)
        vt.setMinGap("car", 0.0)
        vt.setMaxSpeed("car", V_MAX)
        vt.setSpeedFactor("car", 1.0)
        vt.setSpeedDeviation("car", 0.0)
        vt.setAccel("car", A_MAX)
        vt.setDecel("car", -A_MIN)
        vt.setEmergencyDecel("car", -A_MIN)
        self.episode = 0
        self.ids = []

    @staticmethod
    def walk(lanes):
        """[(lane, offset from the path start)], junction-internal lanes included."""
        out, s = [], 0.0
        for i, lane in enumerate(lanes):
            out.append((lane, s))
            s += libsumo.lane.getLength(lane)
            if i + 1 == len(lanes):
                break
            via = next(l[4] for l in libsumo.lane.getLinks(lane) if l[0] == lanes[i + 1])
            while via:
                out.append((via, s))
                s += libsumo.lane.getLength(via)
                via = next((l[4] for l in libsumo.lane.getLinks(via) if l[0] == lanes[i + 1]), "")
        return out

    def locate(self, traffic, x):
        best = None
        for lane, s in self.x_start.items():
            if self.is_traffic[lane] == traffic and s <= x and (best is None or s > best[1]):
                best = (lane, s)
        return best[0], x - best[1]

    def reset(self, specs):
        """Removes the last episode's vehicles, one empty step, places `specs` with fresh ids."""
        live = set(libsumo.vehicle.getIDList())
        for vid in self.ids:
            if vid in live:
                self.veh.remove(vid, libsumo.constants.REMOVE_VAPORIZED)
        libsumo.simulationStep()
        self.episode += 1
        self.ids = [f"e{self.episode}.{slot}" for slot in range(len(specs))]
        self.present = [True] * len(specs)
        for vid, (merge, lane, x, v, length) in zip(self.ids, specs):
            self.veh.add(vid, "merge" if merge else "traffic", "car", "now", "first", "base", "0")
            if length != 5.0:
                self.veh.setLength(vid, length)
            lane_id, pos = self.locate(lane == TRAFFIC, x)
            self.veh.moveTo(vid, lane_id, pos)
            self.veh.setSpeedMode(vid, 0)
            self.veh.setLaneChangeMode(vid, 0)
            self.veh.setPreviousSpeed(vid, v)
        self.merge = [s[0] for s in specs]
        self.length = [s[4] for s in specs]

    def read(self):
        veh, out = self.veh, []
        for slot, vid in enumerate(self.ids):
            if not self.present[slot]:
                continue
            lane = veh.getLaneID(vid)
            x = self.x_start[lane] + veh.getLanePosition(vid)
            out.append(Veh(slot, self.merge[slot], TRAFFIC if self.is_traffic[lane] else RAMP,
                           x, veh.getSpeed(vid), self.length[slot]))
        return out

    def step(self, speeds, merging):
        veh = self.veh
        for slot, v1 in speeds:
            veh.setSpeed(self.ids[slot], v1)
        for slot in merging:
            veh.changeLane(self.ids[slot], self.target_index, DT)
        libsumo.simulationStep()
        if libsumo.simulation.getArrivedNumber() > 0:
            for vid in libsumo.simulation.getArrivedIDList():
                if vid in self.ids:
                    self.present[self.ids.index(vid)] = False
        snap = self.read()
        for v in snap:
            if v.slot in merging and v.lane != TRAFFIC:
                raise RuntimeError(f"SUMO kept {self.ids[v.slot]} on the ramp after changeLane")
        return snap


# ---------------------------------------------------------------------------------------------
# the environment: observations, events, outcome, rewards (docs/model.md §5, 6)


def nearest(snap, me, lane, ahead):
    best = None
    for o in snap:
        if o.slot == me.slot or o.lane != lane:
            continue
        if (o.x > me.x) if ahead else (o.x <= me.x):
            if best is None or ((o.x < best.x) if ahead else (o.x > best.x)):
                best = o
    return best


def gap_to_leader(snap, me):
    lead = nearest(snap, me, me.lane, True)
    return lead.x - lead.length - me.x if lead else MISSING[0]


def observe_merge(snap, me):
    rear = nearest(snap, me, TRAFFIC, False)
    front = nearest(snap, me, TRAFFIC, True)
    rg, rc = (me.x - me.length - rear.x, rear.v - me.v) if rear else MISSING
    fg, fc = (front.x - front.length - me.x, me.v - front.v) if front else MISSING
    return (scale(rg, GAP_R), scale(rc, CLOSE_R), scale(fg, GAP_R), scale(fc, CLOSE_R),
            scale(-me.x, GOAL_GAP_R), scale(me.v, SPEED_R))


def observe_traffic(snap, me):
    ego = snap[0] if snap and snap[0].slot == EGO and snap[0].lane == RAMP else None
    if ego is None:
        (g, c), prox = MISSING, 1.0
    elif me.x > ego.x:
        (g, c), prox = (me.x - me.length - ego.x, ego.v - me.v), 1.0
    else:
        (g, c), prox = (ego.x - ego.length - me.x, me.v - ego.v), -1.0
    gap = gap_to_leader(snap, me)
    tiv = gap / me.v if me.v > 0.0 else (math.inf if gap > 0.0 else 0.0)
    ttg = -me.x / me.v if me.v > 0.0 else (math.inf if -me.x > 0.0 else 0.0)
    return (scale(g, GAP_R), scale(c, CLOSE_R), scale(tiv, TIV_R), scale(ttg, TTG_R), prox)


def crossing_time(x0, v0, x1, v1):
    """When a front going from x0 < 0 to x1 >= 0 reaches the goal line, inside the step."""
    if not (x0 < 0.0 <= x1):
        return None
    a = (v1 - v0) / DT
    d = -x0
    if abs(a) < 1e-12:
        t = d / v0
    else:
        t = 2.0 * d / (v0 + math.sqrt(max(0.0, v0 * v0 + 2.0 * a * d)))
    return min(max(t, 0.0), DT)


def overlap(fa, la, fb, lb):
    return min(fa, fb) - max(fa - la, fb - lb)


def detect_events(before, after):
    """(merged slots, {(lo, hi): at-fault slot}) of one step."""
    merges, hits = [], {}
    prev = {v.slot: v for v in before}
    for m1 in after:
        if not m1.merge:
            continue
        m0 = prev.get(m1.slot)
        if m0 is None or m0.lane != RAMP or m1.lane != TRAFFIC:
            continue
        t = crossing_time(m0.x, m0.v, m1.x, m1.v)
        if t is None:
            t = 0.0 if m0.x >= 0.0 else DT
        merges.append(m1.slot)
        for o1 in after:
            o0 = prev.get(o1.slot)
            if o1.slot == m1.slot or o0 is None or o0.lane != TRAFFIC:
                continue
            a = (o1.v - o0.v) / DT
            xo = o0.x + o0.v * t + 0.5 * a * t * t
            if overlap(0.0, m1.length, xo, o1.length) > TOL:
                key = (min(m1.slot, o1.slot), max(m1.slot, o1.slot))
                hits.setdefault(key, o1.slot if xo <= 0.0 else m1.slot)
    for lane in (RAMP, TRAFFIC):
        # rear to front; on level fronts a merge vehicle counts as ahead
        order = sorted((v for v in after if v.lane == lane), key=lambda v: (v.x, v.merge, v.slot))
        for rear, front in zip(order, order[1:]):
            if overlap(rear.x, rear.length, front.x, front.length) > TOL:
                key = (min(rear.slot, front.slot), max(rear.slot, front.slot))
                hits.setdefault(key, rear.slot)
    return merges, hits


def outcome_of(merges, hits, steps):
    if hits:
        return "collision" if any(EGO in k for k in hits) else "traffic_collision"
    if EGO in merges:
        return "success"
    if steps >= MAX_STEPS:
        return "stall"
    return None


def reward(slot, accel, merges, hits, outcome):
    r, hit = -abs(accel), False
    for k, fault in hits.items():
        if slot in k:
            hit = True
            r += R_AT_FAULT if fault == slot else R_NOT_AT_FAULT
    if slot == EGO:
        if slot in merges and not hit:
            r += R_SUCCESS
    elif outcome is not None and not hit:
        r += R_SUCCESS
    return r


def sample_scenario(rng):
    """(specs, traffic policies, TIV thresholds) of one training episode (docs/model.md §3, 7)."""
    L = rng.uniform(*L_RANGE)
    d = rng.uniform(*D_RANGE)
    gap = rng.uniform(*GAP_RANGE)
    x_ego = -L
    x_ref = x_ego - d
    len_r = rng.uniform(*LEN_RANGE)
    len_f = rng.uniform(*LEN_RANGE)
    specs = [(True, RAMP, x_ego, rng.uniform(*SPEED_RANGE), MERGE_LEN),
             (False, TRAFFIC, x_ref, rng.uniform(*SPEED_RANGE), len_r),
             (False, TRAFFIC, x_ref + gap + len_f, rng.uniform(*SPEED_RANGE), len_f)]
    policies = [None, rng.choice(POLICIES), rng.choice(POLICIES)]
    tivs = [None, rng.uniform(*TIV_RANGE), rng.uniform(*TIV_RANGE)]
    return specs, policies, tivs


# ---------------------------------------------------------------------------------------------
# the self-play loop (rampmerge's Trainer::step)


def train(sumo, episodes, seed, adam_foreach):
    rng = random.Random(seed)
    merge_net = Learner(6, 1000 * seed + 1, adam_foreach)
    traffic_net = Learner(5, 1000 * seed + 2, adam_foreach)
    outcomes = {"success": 0, "collision": 0, "traffic_collision": 0, "stall": 0}
    env_steps = 0
    ego_return_sum = 0.0

    for _ in range(episodes):
        specs, policies, tivs = sample_scenario(rng)
        sumo.reset(specs)
        snap = sumo.read()
        obs = {}
        for v in snap:
            if v.merge:
                obs[v.slot] = observe_merge(snap, v)
            elif policies[v.slot] == "reactive":
                obs[v.slot] = observe_traffic(snap, v)
        steps, outcome = 0, None
        while outcome is None:
            # every vehicle acts: the ego and reactive traffic through their networks, with noise
            accel = {}
            reactive = [v.slot for v in snap if not v.merge and policies[v.slot] == "reactive"]
            if snap and snap[0].slot == EGO:
                accel[EGO] = merge_net.explore([obs[EGO]])[0]
            if reactive:
                for slot, a in zip(reactive, traffic_net.explore([obs[s] for s in reactive])):
                    accel[slot] = a
            for v in snap:
                p = policies[v.slot]
                if p == "constant":
                    brake = gap_to_leader(snap, v) < tivs[v.slot] * v.v - TIV_TOL
                    accel[v.slot] = A_MIN if brake else 0.0
                elif p == "random":
                    accel[v.slot] = rng.uniform(A_MIN, A_MAX)

            # command every vehicle; the ego moves into the traffic lane in the step it reaches
            # the goal line
            speeds, merging = [], []
            for v in snap:
                a = min(max(accel[v.slot], A_MIN), A_MAX)
                accel[v.slot] = a
                v1 = min(max(v.v + a * DT, 0.0), V_MAX)
                speeds.append((v.slot, v1))
                if v.lane == RAMP and v.x + 0.5 * (v.v + v1) * DT >= -GOAL_TOL:
                    merging.append(v.slot)
            before, snap = snap, sumo.step(speeds, merging)
            steps += 1
            env_steps += 1
            merges, hits = detect_events(before, snap)
            outcome = outcome_of(merges, hits, steps)
            done = outcome is not None

            # one transition and one update per controlled vehicle-step (docs/model.md §7)
            present = {v.slot: v for v in snap}
            learners = ([(EGO, merge_net)] if EGO in obs else []) + [(s, traffic_net) for s in reactive]
            for slot, net in learners:
                r = reward(slot, accel[slot], merges, hits, outcome)
                if slot == EGO:
                    ego_return_sum += r
                v = present.get(slot)
                gone = v is None  # drove off the network: terminal for it
                nxt = obs[slot] if gone else (observe_merge(snap, v) if v.merge else observe_traffic(snap, v))
                net.rb.add(obs[slot], (accel[slot] - A_MID) / A_HALF, r, nxt, done or gone)
                net.learn()
                if gone:
                    del obs[slot]
                else:
                    obs[slot] = nxt
        outcomes[outcome] += 1

    losses = {n: (float(l.qf_loss), float(l.actor_loss)) if l.qf_loss is not None else None
              for n, l in (("merge", merge_net), ("traffic", traffic_net))}
    return {"env_steps": env_steps, "outcomes": outcomes,
            "updates": merge_net.updates + traffic_net.updates,
            "merge_updates": merge_net.updates, "traffic_updates": traffic_net.updates,
            "mean_ego_return": ego_return_sum / max(1, episodes),
            "sigma": merge_net.sigma, "last_losses": losses}


# ---------------------------------------------------------------------------------------------
# correctness check (before timing): SUMO's ballistic update and the merge rule


def self_check(sumo):
    """Checks the positions SUMO reports against (v + v') / 2 dt, and the merge in the goal step."""
    specs = [(True, RAMP, -12.0, 25.0, MERGE_LEN), (False, TRAFFIC, -60.0, 22.0, 4.7),
             (False, TRAFFIC, 40.0, 28.0, 5.3)]
    sumo.reset(specs)
    snap = sumo.read()
    for v, (_, lane, x, s, _) in zip(snap, specs):
        assert v.lane == lane and abs(v.x - x) < 1e-9 and abs(v.v - s) < 1e-9, "placement"
    plan = {0: 0.0, 1: 4.0, 2: -5.0}  # ego at constant speed, R accelerates, F brakes
    merged_at = None
    for k in range(8):
        speeds, merging, expect = [], [], {}
        for v in snap:
            v1 = min(max(v.v + plan[v.slot] * DT, 0.0), V_MAX)
            speeds.append((v.slot, v1))
            expect[v.slot] = (v.x + 0.5 * (v.v + v1) * DT, v1)
            if v.lane == RAMP and expect[v.slot][0] >= -GOAL_TOL:
                merging.append(v.slot)
        before, snap = snap, sumo.step(speeds, merging)
        for v in snap:
            x, s = expect[v.slot]
            if abs(v.x - x) > 1e-9 or abs(v.v - s) > 1e-9:
                raise AssertionError(f"slot {v.slot}: SUMO x={v.x:.12f} v={v.v:.12f}, "
                                     f"ballistic x={x:.12f} v={s:.12f}")
        merges, _ = detect_events(before, snap)
        if EGO in merges:
            merged_at = k + 1
    # the ego covers 2.5 m per step from x = -12: it reaches the goal in step 5 and merges then
    if merged_at != 5:
        raise AssertionError(f"ego merged in step {merged_at}, expected step 5")
    return "ballistic positions exact to 1e-9 m over 8 steps; the ego merges in the step it reaches the goal"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    here = os.path.dirname(os.path.abspath(__file__))
    ap.add_argument("--net", default=os.path.join(here, "..", "..", "sumo_networks", "taper"),
                    help="network folder (geometry.toml + .net.xml)")
    ap.add_argument("--episodes", type=int, default=400)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--threads", type=int, default=0, help="torch.set_num_threads (0: torch's default)")
    ap.add_argument("--adam-foreach", choices=("default", "on", "off"), default="default",
                    help="torch.optim.Adam(foreach=...): default lets torch choose")
    a = ap.parse_args()

    default_threads = torch.get_num_threads()
    if a.threads > 0:
        torch.set_num_threads(a.threads)
    foreach = {"default": None, "on": True, "off": False}[a.adam_foreach]

    sumo = Sumo(os.path.abspath(a.net), a.seed)
    libsumo_version = libsumo.simulation.getVersion()[1]
    check = self_check(sumo)

    t0 = time.perf_counter()
    res = train(sumo, a.episodes, a.seed, foreach)
    wall = time.perf_counter() - t0
    libsumo.close()

    res.update({"episodes": a.episodes, "wall_s": wall, "steps_per_s": res["env_steps"] / wall,
                "torch_threads": torch.get_num_threads(), "torch_default_threads": default_threads,
                "torch": torch.__version__, "sumo": libsumo_version, "python": sys.version.split()[0],
                "adam_foreach": a.adam_foreach, "self_check": check})
    print(json.dumps(res))


if __name__ == "__main__":
    main()
