"""posh.distributed.bench on a 2-worker LocalCluster equals the one-process posh.bench, also
when a worker is killed mid-campaign."""

import os
import signal
import threading
import time

import pytest

import posh
import posh.distributed
from conftest import scene_path, without_timing

distributed = pytest.importorskip("distributed")


@pytest.fixture(scope="module")
def client():
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                       dashboard_address=None)
    c = distributed.Client(cluster)
    yield c
    c.close()
    cluster.close()


def campaign():
    return dict(scenes=[posh.load_scene(scene_path("multi_obstacle.yaml")),
                        posh.generate("passage", 3)],
                planners=["POSH", "GPMP2"], runs=3, first_run=2, budget=0.5,
                params={"POSH.chains": 3})


def test_local_cluster_equals_one_process(client):
    one = posh.bench(**campaign())
    many = posh.distributed.bench(client, **campaign())
    assert without_timing(many) == without_timing(one)


def test_a_killed_worker_loses_no_episode(client):
    one = posh.bench(**campaign())
    pids = client.run(os.getpid)  # worker address -> process id
    victim_address, victim = sorted(pids.items())[0]
    killed = threading.Event()

    def kill_when_busy():
        # Kill the worker while it runs an episode of the campaign.
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline:
            if client.processing().get(victim_address):
                os.kill(victim, signal.SIGKILL)
                killed.set()
                return
            time.sleep(0.005)

    killer = threading.Thread(target=kill_when_busy)
    killer.start()
    many = posh.distributed.bench(client, **campaign())
    killer.join()
    assert killed.is_set()
    assert without_timing(many) == without_timing(one)
    assert victim not in client.run(os.getpid).values()  # the nanny started a new process
