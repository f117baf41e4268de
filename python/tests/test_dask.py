"""trajrt.dask.evaluate on a 2-process LocalCluster equals `trajrt eval --json` exactly."""
import distributed  # python3-distributed (tools/bootstrap.sh): missing fails, never skips

import trajrt.dask

from conftest import ETH_MODEL, ETH_SCENE, run_cli


def test_dask_evaluation_is_bit_identical_to_single_process():
    ref = run_cli("eval", "--model", ETH_MODEL, "--data", ETH_SCENE, "--derivative", "central",
                  "--metrics", "ml,bo20", "--seed", "5", "--json")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address=None) as cluster, distributed.Client(cluster) as client:
        got = trajrt.dask.evaluate({"eth_vel": ETH_MODEL}, ETH_SCENE, client, metrics=("ml", "bo20"), seed=5)
        # Each worker built its evaluator once and reused it for every shard.
        cached = client.run(lambda: len(trajrt.dask._EVALUATORS))
    assert set(got) == {"eth_vel"} and set(got["eth_vel"]) == {"eth"}
    assert got["eth_vel"]["eth"] == ref  # every mean, standard error and n, bit for bit
    assert ref["n"] > 300
    assert sorted(cached.values()) == [1, 1]
