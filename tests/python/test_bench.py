"""posh.bench equals `posh bench --json`; CLI shards merged (by the CLI and by posh) equal the
unsharded run, apart from timing fields."""

import json

import posh
from conftest import cli, cli_json, scene_path, without_timing

SCENES = ["multi_obstacle.yaml", "narrow_passage.yaml"]
ARGS = ["--planners", "POSH,GPMP2", "--runs", 2, "--first-run", 4, "--budget", 0.5,
        "--set", "POSH.chains=3", "--no-config", "--quiet", "--threads", 2]


def test_bench_equals_the_cli_and_merged_shards_equal_one_run(tmp_path):
    paths = [scene_path(s) for s in SCENES]
    whole = cli_json(tmp_path, "bench", "--scenes", *paths, *ARGS)
    result = posh.bench(paths, planners=["POSH", "GPMP2"], runs=2, first_run=4,
                        params={"POSH.chains": 3}, budget=0.5, threads=2)
    assert without_timing(result) == without_timing(whole)
    assert [e["runs"] for e in result["totals"]] == [4, 4]

    shards = []
    for k in range(3):
        shards.append(tmp_path / ("shard%d.json" % k))
        _, out, _ = cli("bench", "--scenes", *paths, *ARGS, "--shard", "%d/3" % k,
                        "--json", shards[-1])
        assert "shard %d/3: " % k in out
    # 2 scenes x 2 planners x 2 runs = 8 episodes: shard k holds indices k, k + 3, ...
    assert [len(json.loads(s.read_text())["episodes"]) for s in shards] == [3, 3, 2]
    merged_file = tmp_path / "merged.json"
    _, out, _ = cli("bench", "merge", *reversed(shards), "--json", merged_file, "--markdown",
                    tmp_path / "merged.md", "--plots", tmp_path / "plots")
    merged = json.loads(merged_file.read_text())
    assert without_timing(merged) == without_timing(whole)
    assert "| Success Rate (%) |" in (tmp_path / "merged.md").read_text()
    assert (tmp_path / "plots" / "index.html").exists()
    assert without_timing(posh.merge_shards(shards)) == without_timing(whole)
