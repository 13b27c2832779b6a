"""Benchmark campaigns on a Dask cluster (python3-distributed).

    from dask.distributed import Client
    import posh, posh.distributed
    client = Client("tcp://scheduler:8786")          # or Client(LocalCluster(...))
    table = posh.distributed.bench(client, scenes=[posh.generate("forest", s) for s in range(20)],
                                   planners=["POSH", "GPMP2"], runs=10)

Each episode (scene x planner x run) is one Dask task: it runs shard `index` of `episodes`
(posh bench --shard index/episodes), and the client merges the shards as `posh bench merge`
does, so the dict equals posh.bench's with the same arguments apart from timing fields. Scenes
travel as their YAML (a scene on an occupancy map refers to its map file, which the workers
must then see at the same path). A task whose worker dies is run again elsewhere: Dask
reschedules it (up to the scheduler's distributed.scheduler.allowed-failures, 3 by default),
and `retries` re-runs a task that raised.
"""

import uuid as _uuid

import posh as _posh_pkg
from posh import _posh


def _episode(campaign, index, count):
    """Runs one episode on a worker: shard `index` of `count`, as its shard file's text."""
    scenes = [_posh_pkg.scene_from_yaml(text, file) for text, file in campaign["scenes"]]
    return _posh.bench_json(scenes, campaign["planners"], campaign["runs"],
                            campaign["first_run"], campaign["params"], campaign["config_text"],
                            campaign["config_name"], 1, campaign["budget"], index, count, True)


def bench(client, scenes, planners=("POSH", "GPMP2", "GPMPGraph"), runs=10, first_run=0,
          params=None, config=None, threads=1, budget=0.5, retries=3):
    """posh.bench's campaign with one Dask task per episode on `client`'s cluster; returns
    the same dict. `threads` is accepted for posh.bench's signature: each task runs one
    episode on one thread (give a worker as many threads, or processes, as it has cores).
    Raises what posh.bench raises for bad input, before any task is sent."""
    c = _posh_pkg._campaign(scenes, planners, runs, first_run, params, config, budget)
    _posh_pkg._check_int("threads", threads, 1)
    _posh_pkg._check_int("retries", retries, 0)
    count = c["episodes"]
    campaign = dict(c)
    campaign["scenes"] = [(s.to_yaml(), s.source_file or "<scene %d>" % i)
                          for i, s in enumerate(c["scenes"])]
    del campaign["episodes"]
    tag = _uuid.uuid4().hex[:12]
    futures = [client.submit(_episode, campaign, i, count, key="posh-episode-%s-%d" % (tag, i),
                             retries=retries, pure=False)
               for i in range(count)]
    texts = client.gather(futures)
    return _posh_pkg.merge_shards(texts)
