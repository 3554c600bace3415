"""Hardware ceiling of two cores for the batched kernel: the same 64-copy kernel window (100 control
steps after 20, action 0, as `pcenv benchmark --batched`) timed in one process alone, then in two
independent processes at once (no threads, no GIL, nothing shared); 1, 2, 1, 2 processes, five
windows each, the medians summed. Usage: .venv/bin/python scripts/two_process_ceiling.py ID"""
import sys, time, json, subprocess, os
import numpy as np

def window(env_id, reps):
    from pcenv.envs.vector_benchmark import make_venv, warm_up
    v = make_venv(env_id, 64, 1)
    a = np.zeros(v.action_space.shape, dtype=np.float32)
    b, rows = v.unwrapped._batch, np.arange(64)
    out = []
    for _ in range(reps):
        warm_up(v, a)
        t0 = time.perf_counter()
        for _ in range(100):
            b.run(rows)
        out.append(time.perf_counter() - t0)
    return out

if __name__ == "__main__":
    if sys.argv[1] == "child":
        # wait for the go file so both children start their windows together
        go = sys.argv[3]
        import gymnasium  # noqa: warm imports
        while not os.path.exists(go):
            time.sleep(0.001)
        print(json.dumps(window(sys.argv[2], int(sys.argv[4]))))
        sys.exit()
    env_id = sys.argv[1]
    res = {}
    for n_proc in (1, 2, 1, 2):
        go = f"/tmp/go-{os.getpid()}-{n_proc}-{time.time()}"
        ps = [subprocess.Popen([sys.executable, __file__, "child", env_id, go, "5"], stdout=subprocess.PIPE, text=True,
                               stderr=subprocess.DEVNULL) for _ in range(n_proc)]
        time.sleep(8.0)
        open(go, "w").close()
        times = [json.loads(p.communicate()[0]) for p in ps]
        best = [min(t) for t in times]
        med = [float(np.median(t)) for t in times]
        rate = sum(64 * 100 / m for m in med)
        print(f"{env_id} {n_proc} process(es): window medians {np.round(med, 4)} s, total copy-steps/s {rate:,.0f}")
        res.setdefault(n_proc, []).append(rate)
    print(f"{env_id}: two processes / one = {np.mean(res[2]) / np.mean(res[1]):.2f}")
