"""Sweeps on Dask: a LocalCluster, resuming, a sweep killed mid-way, a worker that dies, and a
separately started ``dask scheduler`` + ``dask worker`` on 127.0.0.1.

Every process a test starts binds to 127.0.0.1 only and is ended by the test (also when it
fails); subprocesses have timeouts. Scenes: 400 particles, 200 steps: an unstressed block in
free fall, which moves as a rigid body, u = g t^2 / 2 (exact for the leapfrog with a constant
acceleration; the summary is checked against it).
"""

import csv
import json
import os
import signal
import subprocess
import sys
import time
from contextlib import contextmanager
from pathlib import Path

import pytest

from chipsim.batch import load_sweep, run_sweep
from chipsim.batch.runner import RESULT, RUNNING, execute_run

T = 2e-3
BASE = {"sceneType": "MCA_BLOCK", "dimension": 2, "timeStepMode": "fixed", "stepTime": 1e-5,
        "maxSimulationTime": 0.1, "blockDimensions": [0.01, 0.01, 0.01],
        "blockPosition": [0.0, 0.01, 0.0], "blockMaterial": "Steel", "floorMaterial": "None",
        "sampleDistanceTable": [{"material": "Steel", "value": 0.0005}],
        # a soft steel (E = 100 kPa): dt = 1e-5 s is below the stability bound (1.3e-5 s) of
        # an interacting solver too, and the unstressed block falls as a rigid body
        "youngsModulusTable": [{"material": "Steel", "value": 1e5}]}
GRAVITY = [0.0, 9.81, 20.0]
#: columns that depend on the machine's speed, not on the run
TIMING = {"wall_seconds"}


def write_sweep(tmp_path, values=GRAVITY, **extra):
    (tmp_path / "base.json").write_text(json.dumps(BASE))
    path = tmp_path / "gravity.json"
    path.write_text(json.dumps({"project": "base.json", "maxSimulationTime": T,
                                "parameters": {"gravityTable.Steel": values}, **extra}))
    return path


def chipsim(*args, timeout=120):
    return subprocess.run([sys.executable, "-m", "chipsim", *map(str, args)],
                          capture_output=True, text=True, timeout=timeout,
                          stdin=subprocess.DEVNULL)


def summary(out: Path) -> list[dict]:
    with open(out / "summary.csv", newline="") as f:
        return list(csv.DictReader(f))


def check_gravity_summary(rows, values=GRAVITY):
    assert [float(r["gravityTable.Steel"]) for r in rows] == values
    assert [r["status"] for r in rows] == ["ok"] * len(values)
    for r, g in zip(rows, values):
        assert r["stable"] == "True" and int(r["steps"]) == 200
        assert float(r["max_displacement"]) == pytest.approx(0.5 * g * T ** 2, rel=1e-9,
                                                             abs=1e-15)
        assert abs(float(r["energy_growth_peak"])) < 1e-12


@pytest.fixture(scope="module", autouse=True)
def solver_compiled(tmp_path_factory):
    """One run in this process first: it compiles the solver's numba kernels into the cache
    (once, some seconds when the cache is cold), so the runs' processes load them instead of
    compiling them two at a time."""
    import numba

    from chipsim.batch.runner import run_one
    folder = tmp_path_factory.mktemp("warm")
    (folder / "project.json").write_text(json.dumps(dict(BASE, maxSimulationTime=1e-4)))
    before = numba.get_num_threads()
    numba.set_num_threads(1)
    try:
        assert run_one(folder, log=lambda line: None)["status"] == "ok"
    finally:
        numba.set_num_threads(before)


@pytest.fixture(scope="module")
def local_sweep(tmp_path_factory):
    """The gravity sweep run once through the command line on a local cluster of 2 workers."""
    tmp = tmp_path_factory.mktemp("local")
    path, out = write_sweep(tmp), tmp / "out"
    first = chipsim("sweep", path, "--out", out, "--workers", "2")
    assert first.returncode == 0, first.stdout + first.stderr
    return path, out, first.stdout


def test_local_cluster_sweep_then_nothing_new(local_sweep):
    path, out, stdout = local_sweep
    assert "3 to run on a local cluster (2 workers x 1 numba threads)" in stdout
    assert "[3/3 done, 0 failed, 0 remaining, ETA 0:00:00]" in stdout
    rows = summary(out)
    check_gravity_summary(rows)
    assert (out / "summary.png").stat().st_size > 10_000
    for r in rows:
        folder = out / "runs" / r["run"]
        res = json.loads((folder / RESULT).read_text())
        assert res["hash"] == r["hash"] and res["numba_threads"] == 1
        assert (folder / "state_00000200.h5").exists() and (folder / "particles.pvd").exists()
    stamps = {p: p.stat().st_mtime_ns for p in out.glob("runs/*/*")}

    lines = []
    again = run_sweep(load_sweep(path), out, workers=2, log=lines.append)
    assert again.ran == [] and again.skipped == [0, 1, 2] and again.failed == []
    assert "sweep gravity: all 3 runs finished earlier; nothing to run" in lines
    assert {p: p.stat().st_mtime_ns for p in out.glob("runs/*/*")} == stamps
    assert summary(out) == rows


def _wait_for(predicate, timeout, what):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return
        time.sleep(0.05)
    raise AssertionError(f"timed out after {timeout} s waiting for {what}")


@contextmanager
def process_group(cmd, log):
    """Start ``cmd`` in its own process group; SIGKILL the whole group on the way out."""
    with open(log, "w") as f:
        proc = subprocess.Popen(cmd, stdout=f, stderr=subprocess.STDOUT,
                                stdin=subprocess.DEVNULL, start_new_session=True)
    try:
        yield proc
    finally:
        try:                                   # the group: children outlive their leader
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        proc.wait(timeout=30)


def test_a_sweep_killed_mid_way_reruns_only_the_unfinished_run(tmp_path):
    """SIGKILL to the whole sweep (driver, cluster, run process) while its 2nd run steps."""
    # two workers (one numba thread each): a run of 200 steps beside one of 10000
    (tmp_path / "base.json").write_text(json.dumps(BASE))
    path = tmp_path / "steps.json"
    path.write_text(json.dumps({"project": "base.json",
                                "parameters": {"maxSimulationTime": [0.002, 0.1]}}))
    out = tmp_path / "out"
    with process_group([sys.executable, "-m", "chipsim", "sweep", str(path), "--out",
                        str(out), "--workers", "2"], tmp_path / "first.log") as proc:
        def second_run_stepping():
            results = list(out.glob(f"runs/*/{RESULT}"))
            running = [p.parent for p in out.glob(f"runs/*/{RUNNING}")]
            return len(results) == 1 and any((d / "series.csv").exists() for d in running)
        _wait_for(second_run_stepping, 90, "the short run to finish while the long one steps")
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait(timeout=30)
    done = [p.parent.name for p in out.glob(f"runs/*/{RESULT}")]
    killed = [p.parent.name for p in out.glob(f"runs/*/{RUNNING}")]
    assert len(done) == 1 and len(killed) == 1 and done != killed
    assert not (out / "summary.csv").exists()
    stamp = (out / "runs" / done[0] / RESULT).stat().st_mtime_ns

    lines = []
    again = run_sweep(load_sweep(path), out, workers=2, log=lines.append)
    assert again.skipped == [0] and again.ran == [1] and again.failed == [], lines
    assert (out / "runs" / done[0] / RESULT).stat().st_mtime_ns == stamp
    rows = summary(out)
    assert [r["status"] for r in rows] == ["ok", "ok"]
    assert [int(r["steps"]) for r in rows] == [200, 10000]
    assert not list(out.glob(f"runs/*/{RUNNING}"))


def listening(proc) -> list[str]:
    """Addresses a process listens on."""
    conns = getattr(proc, "net_connections", None) or proc.connections
    return [c.laddr.ip for c in conns("inet") if c.status == "LISTEN"]


def dies_on_the_second_value(run_dir, digest, timeout, limit, threads):
    """A task whose worker process dies (os._exit) for one run, as if killed or out of memory.

    The others run as usual and report where their worker and its nanny listen.
    """
    if "=9.81-" in run_dir:
        os._exit(3)
    import psutil
    res = execute_run(run_dir, digest, timeout, limit, threads)
    me = psutil.Process()
    res["listening"] = listening(me) + listening(me.parent())
    return res


def test_a_worker_that_dies_loses_only_its_run(tmp_path):
    import cloudpickle
    cloudpickle.register_pickle_by_value(sys.modules[__name__])
    path, out = write_sweep(tmp_path), tmp_path / "out"
    lines = []
    outcome = run_sweep(load_sweep(path), out, workers=2, task=dies_on_the_second_value,
                        log=lines.append)
    statuses = [(r or {}).get("status") for r in outcome.results]
    assert statuses == ["ok", "failed", "ok"], lines
    assert outcome.failed == [1]
    assert "KilledWorker" in outcome.results[1]["reason"]
    assert [r["status"] for r in summary(out)] == ["ok", "failed", "ok"]
    for k in (0, 2):                 # the local cluster's workers and nannies: loopback only
        assert outcome.results[k]["listening"], outcome.results[k]
        assert set(outcome.results[k]["listening"]) == {"127.0.0.1"}

    # again, with one more value: the failed run and the new one run, the others are skipped
    lines = []
    again = run_sweep(load_sweep(write_sweep(tmp_path, GRAVITY + [5.0])), out, workers=2,
                      log=lines.append)
    assert again.skipped == [0, 2] and again.ran == [1, 3] and again.failed == [], lines
    check_gravity_summary(summary(out), GRAVITY + [5.0])


@contextmanager
def dask_cluster(tmp_path, workers=2):
    """``dask scheduler`` + ``dask worker`` as separate processes, on 127.0.0.1 only."""
    dask = str(Path(sys.executable).with_name("dask"))
    scheduler_file = tmp_path / "scheduler.json"
    with process_group([dask, "scheduler", "--host", "127.0.0.1", "--port", "0",
                        "--no-dashboard", "--scheduler-file", str(scheduler_file)],
                       tmp_path / "scheduler.log"):
        _wait_for(scheduler_file.exists, 60, "the scheduler")
        address = json.loads(scheduler_file.read_text())["address"]
        assert address.startswith("tcp://127.0.0.1:")
        with process_group([dask, "worker", address, "--host", "127.0.0.1", "--nworkers",
                            str(workers), "--nthreads", "1", "--no-dashboard",
                            "--local-directory", str(tmp_path / "dask-worker")],
                           tmp_path / "worker.log"):
            from distributed import Client
            with Client(address, timeout="30s") as client:
                client.wait_for_workers(workers, timeout=60)
                addresses = list(client.scheduler_info()["workers"])
            assert len(addresses) == workers
            assert all(a.startswith("tcp://127.0.0.1:") for a in addresses), addresses
            yield address


def test_an_existing_cluster_gives_the_same_summary(tmp_path, local_sweep):
    path, local, _ = local_sweep
    with dask_cluster(tmp_path) as address:
        remote = chipsim("sweep", path, "--out", tmp_path / "remote", "--scheduler", address)
    assert remote.returncode == 0, remote.stdout + remote.stderr
    assert f"3 to run on the cluster at {address}" in remote.stdout
    a, b = summary(local), summary(tmp_path / "remote")
    strip = [{k: v for k, v in r.items() if k not in TIMING} for r in a]
    assert strip == [{k: v for k, v in r.items() if k not in TIMING} for r in b]
    check_gravity_summary(b)
