"""Several environments in one process (the extra ones in worker processes) and the vector env
give the same episodes as single ones; bad input is a Python exception, never a crash."""
import numpy as np
import pytest

import rampmerge
from conftest import THREE_VEHICLE


def ego_episode(step, reset, action):
    obs, info = reset()
    xs, done = [info["x"]], False
    while not done:
        obs, r, te, tr, info = step(action)
        xs.append(info["x"])
        done = te or tr
    return xs, info["outcome"]


def test_two_envs_in_one_process_equal_single_ones():
    first = rampmerge.gym_env(config=THREE_VEHICLE, seed=10)
    second = rampmerge.gym_env(config=THREE_VEHICLE, seed=11)  # SUMO taken: a worker process
    try:
        assert not first.in_worker and second.in_worker
        a = [ego_episode(first.step, first.reset, [1.0]) for _ in range(2)]
        b = [ego_episode(second.step, second.reset, [1.0]) for _ in range(2)]
    finally:
        second.close()
        first.close()
    # alone, in this process, each gives the same
    for seed, want in ((10, a), (11, b)):
        env = rampmerge.gym_env(config=THREE_VEHICLE, seed=seed)
        try:
            assert not env.in_worker
            assert [ego_episode(env.step, env.reset, [1.0]) for _ in range(2)] == want
        finally:
            env.close()


def test_an_evaluation_env_beside_a_training_env(checkpoint):
    train = rampmerge.parallel_env(config=THREE_VEHICLE, seed=1, traffic_policy="reactive")
    evaluate = rampmerge.parallel_env(config=THREE_VEHICLE, seed=1, traffic_policy="reactive")
    try:
        o1, _ = train.reset()
        o2, _ = evaluate.reset()
        assert o1.keys() == o2.keys()
        for k in o1:
            np.testing.assert_array_equal(o1[k], o2[k])
        s1 = train.step({a: 0.5 for a in train.agents})
        s2 = evaluate.step({a: 0.5 for a in evaluate.agents})
        assert s1[1] == s2[1] and s1[4] == s2[4]
    finally:
        evaluate.close()
        train.close()


@pytest.mark.parametrize("where, n", [("here", 2), ("workers", 2), ("here", 3), ("taken", 2)])
def test_vector_env_equals_single_envs(where, n):
    # environment 0 in this process (its SUMO free) or in a worker (worker=True, or the SUMO
    # taken by another environment); with 2 environments on 2 cores the hand-off spins, with 3
    # processes it sleeps at once
    steps = 60
    actions = np.random.default_rng(0).uniform(-5, 4, (steps, n))
    other = rampmerge.gym_env(config=THREE_VEHICLE, seed=1) if where == "taken" else None
    try:
        venv = rampmerge.vector_env(n, config=THREE_VEHICLE, seed=20,
                                    worker=True if where == "workers" else None)
    finally:
        if other is not None:
            other.close()
    with venv:
        assert venv.in_worker == [where != "here"] + [True] * (n - 1)
        assert (venv.spin_us > 0) == (n == 2 and where == "here")
        obs, infos = venv.reset()
        assert obs.shape == (n, 6) and obs.dtype == np.float32
        rows = [(obs.copy(), None, None, None, infos["x"].copy())]
        for t in range(steps):
            obs, rew, te, tr, infos = venv.step(actions[t])
            assert rew.shape == te.shape == tr.shape == (n,)
            rows.append((obs.copy(), rew, te, tr, infos))
    for i in range(n):
        env = rampmerge.gym_env(config=THREE_VEHICLE, seed=20 + i)
        ended = 0
        try:
            obs, info = env.reset()
            np.testing.assert_array_equal(obs, rows[0][0][i])
            assert info["x"] == rows[0][4][i]
            for t in range(steps):
                obs, r, te, tr, info = env.step([actions[t, i]])
                _, vr, vte, vtr, vinfo = rows[t + 1]
                assert (r, te, tr) == (vr[i], vte[i], vtr[i])
                if te or tr:  # same-step autoreset: the ended episode is in final_*
                    assert vinfo["_final_obs"][i]
                    np.testing.assert_array_equal(vinfo["final_obs"][i], obs)
                    # every key, as gym_env's step gives it (NaN x or speed: the ego is gone)
                    final = vinfo["final_info"][i]
                    assert final.keys() == info.keys()
                    for k, v in info.items():
                        assert final[k] == v or (v != v and final[k] != final[k]), k
                    ended += 1
                    obs, info = env.reset()
                else:
                    assert not vinfo.get("_final_obs", np.zeros(n, bool))[i]
                np.testing.assert_array_equal(obs, rows[t + 1][0][i])
        finally:
            env.close()
        assert ended >= 1  # the autoreset was exercised


def test_bad_input_is_a_clear_exception(penv):
    penv.reset(seed=1)
    with pytest.raises(ValueError, match="unknown agent 'bogus'.*live agents: ego"):
        penv.step({"ego": 0.0, "bogus": 0.0})
    with pytest.raises(ValueError, match="not a finite acceleration"):
        penv.step({"ego": float("nan")})
    with pytest.raises(ValueError, match="shape \\(2,\\)"):
        penv.step({"ego": np.zeros(2)})
    with pytest.raises(ValueError, match="expected a number"):
        penv.step({"ego": "fast"})
    with pytest.raises(ValueError, match="no action for live agent 'ego'"):
        penv.step({})
    with pytest.raises(TypeError, match="dict"):
        penv.step([0.0])
    with pytest.raises(ValueError, match="unknown key 'ramp'"):
        penv.reset(options={"ramp": 10.0})
    with pytest.raises(ValueError, match="does not fit the ramp"):
        penv.reset(options={"ramp_length": 5000.0})
    with pytest.raises(ValueError, match="seed"):
        penv.reset(seed=-1)
    # none of that broke the environment
    obs, _ = penv.reset(seed=1)
    penv.step({"ego": np.array([1.0], np.float32)})
    penv.step({"ego": np.float32(1.0)})


def test_bad_arguments_are_clear_exceptions(tmp_path):
    with pytest.raises(FileNotFoundError, match="no_such.toml"):
        rampmerge.parallel_env(config=tmp_path / "no_such.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("seed = 1\n[scene]\nkind = \"nine_vehicle\"\n")
    with pytest.raises(rampmerge.ConfigError, match="nine_vehicle"):
        rampmerge.gym_env(config=bad)
    with pytest.raises(ValueError, match="unknown policy 'smart'"):
        rampmerge.parallel_env(config=THREE_VEHICLE, traffic_policy="smart")
    with pytest.raises(rampmerge.ConfigError, match="nope"):
        rampmerge.gym_env(config=THREE_VEHICLE, overrides={"scene.nope": 1})
    with pytest.raises(FileNotFoundError, match="missing.ckpt"):
        rampmerge.load_policy(tmp_path / "missing.ckpt")
    with pytest.raises(ValueError, match="'merge' or 'traffic'"):
        rampmerge.load_policy(bad, network="both")
    with pytest.raises(rampmerge.CheckpointError):
        rampmerge.load_policy(bad)  # not a checkpoint
    with pytest.raises(rampmerge.ConfigError, match="unknown ego 'hero'"):
        rampmerge.standard_test(config=THREE_VEHICLE, ego="hero")
    with pytest.raises(ValueError, match="n must be"):
        rampmerge.vector_env(0, config=THREE_VEHICLE)
    # the failed constructions left this process's SUMO free
    env = rampmerge.gym_env(config=THREE_VEHICLE)
    try:
        assert not env.in_worker
    finally:
        env.close()


def test_policy_input_checks(checkpoint):
    p = rampmerge.load_policy(checkpoint)
    with pytest.raises(ValueError, match="shape \\(6,\\)"):
        p.act(np.zeros(5))
    with pytest.raises(ValueError, match="NaN"):
        p.act(np.full(6, np.nan))
    with pytest.raises(ValueError, match="\\(n, 6\\)"):
        p.act_batch(np.zeros(6))
    import pickle
    q = pickle.loads(pickle.dumps(p))
    assert q.act(np.zeros(6)) == p.act(np.zeros(6))


def _memfd_links() -> list:
    """This process's descriptors and mappings of a vector environment's shared memory."""
    import os
    fds = []
    for fd in os.listdir("/proc/self/fd"):
        try:
            if "rampmerge-vector" in os.readlink(f"/proc/self/fd/{fd}"):
                fds.append(fd)
        except OSError:
            pass
    with open("/proc/self/maps") as f:
        maps = [line for line in f if "rampmerge-vector" in line]
    return fds + maps


def _alive(pid: int) -> bool:
    import os
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    with open(f"/proc/{pid}/stat") as f:  # a zombie is not alive
        return f.read().rsplit(")", 1)[1].split()[0] != "Z"


def test_vector_env_close_frees_its_shared_memory_and_workers():
    import os
    shm_before = set(os.listdir("/dev/shm"))
    assert _memfd_links() == []
    venv = rampmerge.vector_env(2, config=THREE_VEHICLE, seed=3)
    try:
        pids = venv.worker_pids
        assert pids[0] is None and pids[1] is not None  # environment 0 runs here
        venv.reset()
        venv.step(np.zeros(2))
        assert _memfd_links() != []  # the descriptor (and mmap's copy of it), the mapping
        assert _alive(pids[1])
    finally:
        venv.close()
    venv.close()  # idempotent
    assert _memfd_links() == []
    assert not _alive(pids[1])
    env = rampmerge.gym_env(config=THREE_VEHICLE, seed=3)  # this process's SUMO is free again
    try:
        assert not env.in_worker
    finally:
        env.close()
    assert set(os.listdir("/dev/shm")) == shm_before  # an anonymous memfd: no name was made
    with pytest.raises(RuntimeError, match="closed"):
        venv.step(np.zeros(2))


def test_vector_env_worker_death_is_a_clear_exception():
    import os
    import signal
    venv = rampmerge.vector_env(2, config=THREE_VEHICLE, seed=4)
    try:
        pids = venv.worker_pids
        venv.reset()
        venv.step(np.zeros(2))
        os.kill(pids[1], signal.SIGKILL)
        with pytest.raises(rampmerge.WorkerError,
                           match=f"worker process {pids[1]} ended \\(exit status -9\\)"):
            venv.step(np.zeros(2))
        # the vector environment closed itself: its SUMO here and the shared memory are gone
        with pytest.raises(RuntimeError, match="closed"):
            venv.step(np.zeros(2))
        assert _memfd_links() == []
    finally:
        venv.close()
    # and this process can make a new one
    with rampmerge.vector_env(2, config=THREE_VEHICLE, seed=4) as again:
        again.reset()
        again.step(np.zeros(2))


@pytest.mark.parametrize("bad", [0, 1])
def test_vector_env_step_error_keeps_the_hand_off_in_step(bad):
    # an exception raised by one environment's step (here: bad = 0, or a worker: bad = 1) reaches
    # the caller once every environment answered; the next step works. (A NaN cannot pass
    # step()'s checks, so it is written to the shared row directly to make the core refuse it.)
    venv = rampmerge.vector_env(2, config=THREE_VEHICLE, seed=5)
    try:
        assert venv.in_worker == [False, True]
        venv.reset()
        action = [0.0, 0.0]
        action[bad] = float("nan")
        venv._rows["action"] = action
        extras, error = venv._round()
        assert isinstance(error, ValueError) and "finite" in str(error)
        obs, rew, te, tr, infos = venv.step(np.zeros(2))
        assert obs.shape == (2, 6) and np.all(np.isfinite(obs))
    finally:
        venv.close()


def test_a_ctrl_c_sent_to_the_workers_leaves_them_serving():
    # Ctrl-C in a terminal reaches every process of the group, the workers too; the caller owns
    # it, so a worker ignores it: the vector environment (steps, episode ends, reset, close) and a
    # gym_env in a worker go on as if nothing happened
    import os
    import signal
    venv = rampmerge.vector_env(2, config=THREE_VEHICLE, seed=8)
    env = rampmerge.gym_env(config=THREE_VEHICLE, seed=8, worker=True)
    try:
        venv.reset()
        env.reset()
        for pid in venv.worker_pids[1:] + [env._core.pid]:
            os.kill(pid, signal.SIGINT)
        ends = 0
        for _ in range(120):  # a few episode ends in each environment
            _, _, te, tr, _ = venv.step(np.zeros(2))
            ends += int(te[1] or tr[1])
        assert ends >= 1
        venv.reset(seed=3)  # a call after the signal
        _, _, te, tr, _ = env.step([0.0])
        env.reset()
        assert all(_alive(p) for p in venv.worker_pids[1:] + [env._core.pid])
    finally:
        pids = venv.worker_pids[1:] + [env._core.pid]
        venv.close()
        env.close()
    assert not any(_alive(p) for p in pids)


def test_an_interrupted_call_is_not_answered_by_the_next_one():
    # a KeyboardInterrupt while waiting for a worker leaves its answer in the socket: the next
    # call must not take it for its own
    env = rampmerge.gym_env(config=THREE_VEHICLE, seed=6, worker=True)
    try:
        env.reset()
        worker = env._core.worker

        def interrupted():
            raise KeyboardInterrupt

        worker.conn.recv = interrupted  # the next answer's read is interrupted
        with pytest.raises(KeyboardInterrupt):
            env.step([0.0])
        del worker.conn.recv
        with pytest.raises(rampmerge.WorkerError, match="interrupted \\(KeyboardInterrupt\\)"):
            env.step([0.0])
    finally:
        env.close()
    assert not _alive(worker.pid)


def test_an_interrupted_vector_step_closes_the_vector_env():
    # Ctrl-C while this process waits for a worker (stopped here, so it cannot answer): the
    # KeyboardInterrupt comes out of the wait, and the vector environment closes itself
    import os
    import signal
    venv = rampmerge.vector_env(2, config=THREE_VEHICLE, seed=7)
    pid = venv.worker_pids[1]

    def interrupt(signum, frame):
        os.kill(pid, signal.SIGCONT)
        raise KeyboardInterrupt

    previous = signal.signal(signal.SIGALRM, interrupt)
    try:
        venv.reset()
        os.kill(pid, signal.SIGSTOP)
        signal.setitimer(signal.ITIMER_REAL, 0.3)
        with pytest.raises(KeyboardInterrupt):
            venv.step(np.zeros(2))
        with pytest.raises(RuntimeError, match="closed"):
            venv.step(np.zeros(2))
        assert not _alive(pid)
        assert _memfd_links() == []
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)
        if _alive(pid):
            os.kill(pid, signal.SIGCONT)
        venv.close()


def test_the_workers_of_a_killed_process_exit():
    # a worker waits for its next step in C++ (spinning, then asleep on a futex); it looks at its
    # socket between sleeps, so it exits soon after its parent is killed
    import os
    import signal
    import subprocess
    import sys
    import time
    code = ("import numpy as np, rampmerge, sys, time\n"
            f"v = rampmerge.vector_env(2, config={str(THREE_VEHICLE)!r}, seed=8)\n"
            "v.reset(); v.step(np.zeros(2))\n"
            "print(v.worker_pids[1], flush=True)\n"
            "time.sleep(60)\n")
    parent = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True,
                              env=dict(os.environ))
    try:
        pid = int(parent.stdout.readline())
        assert _alive(pid)
        parent.send_signal(signal.SIGKILL)
        parent.wait(timeout=10)
        deadline = time.monotonic() + 10
        while _alive(pid) and time.monotonic() < deadline:
            time.sleep(0.05)
        assert not _alive(pid)
    finally:
        parent.kill()
        parent.wait()
