"""The ETH/UCY evaluation (`trajrt eval`) sharded across the workers of a Dask cluster.

    from distributed import Client
    import trajrt.dask
    client = Client("tcp://scheduler:8786")          # or Client(LocalCluster(...))
    results = trajrt.dask.evaluate({"eth": "eth_vel.trajrt"}, "raw/eth/test", client)
    results["eth"]["eth"]["ml_ade"]                   # model name -> data set -> metrics

The unit of work is one (scene, timestep): every node evaluated at it, with the seeds
`trajrt eval` uses there (derived from the seed, the scene's index and t alone). Each
worker loads each model and data set once (a per-process cache) and returns one record
per node-timestep; the reduction adds the records in `trajrt eval`'s order (scene,
timestep, node), so the result is bit-identical to the single-process evaluation.
"""
import json

from . import _core

__all__ = ["evaluate"]

# Per worker process: (model path, files, derivative, metrics, seed, prune) -> _core.Evaluator.
_EVALUATORS = {}


def _evaluator(model_path, files, derivative, metrics, seed, prune_mass, prune_topk):
    key = (model_path, tuple(files), derivative, tuple(metrics), seed, prune_mass, prune_topk)
    ev = _EVALUATORS.get(key)
    if ev is None:
        model = _core.Model.load(model_path)
        ev = _core.Evaluator(model, list(files), derivative, list(metrics), seed, prune_mass, prune_topk)
        _EVALUATORS[key] = ev
    return ev


def _evaluate_shard(timesteps, model_path, files, derivative, metrics, seed, prune_mass, prune_topk):
    ev = _evaluator(model_path, files, derivative, metrics, seed, prune_mass, prune_topk)
    return ev.evaluate([tuple(ts) for ts in timesteps])


def _timesteps(model_path, files, derivative, metrics, seed, prune_mass, prune_topk):
    return _evaluator(model_path, files, derivative, metrics, seed, prune_mass, prune_topk).timesteps()


def _shards(timesteps, count):
    # Interleaved, so that every shard gets early and late (busy and quiet) timesteps alike.
    return [timesteps[i::count] for i in range(count) if timesteps[i::count]]


def evaluate(models, data, client, metrics=("ml", "bo20", "kde"), *, seed=0, derivative="central",
             prune_mass=0.0, prune_topk=0, shards_per_worker=4):
    """Evaluates models on ETH/UCY data across the workers of `client`.

        models: a .trajrt path, or a dict {name: path}; a path may hold "{dataset}", replaced
            by each data set's name (as `trajrt eval --model`).
        data: a raw tracker file, a folder of them, a root of eth/hotel/univ/zara1/zara2
            test folders, a Trajectron++ processed environment (X_test.pkl) or a folder of
            them (as `trajrt eval --data`). The paths must be readable on the workers.
        client: a distributed.Client of an existing cluster.
        metrics: any of "ml", "bo20", "kde" (as `trajrt eval --metrics`).
        seed (int): the sampling seed (as `trajrt eval --seed`).
        derivative (str): "central" or "causal" (as `trajrt eval --derivative`).
        prune_mass, prune_topk: latent-mode pruning (as `trajrt eval --prune-mass/--prune-topk`).
        shards_per_worker (int): tasks per worker and data set (more balance the load better).

    Returns {model name: {data set name: metrics}}, each metrics dict holding exactly what
    `trajrt eval --json` prints for that data set ("ml_ade", "ml_ade_se", ..., "n"); a model
    given as a path is named by that path.
    """
    if isinstance(models, str):
        models = {models: models}
    metrics = list(metrics)
    datasets = _core.find_datasets(str(data))
    workers = max(1, len(client.scheduler_info()["workers"]))
    results = {}
    for name, path in models.items():
        per_dataset = {}
        for ds_name, files in datasets:
            model_path = str(path).replace("{dataset}", ds_name)
            args = (model_path, tuple(files), derivative, tuple(metrics), int(seed), float(prune_mass),
                    int(prune_topk))
            timesteps = client.submit(_timesteps, *args, pure=False).result()
            futures = [client.submit(_evaluate_shard, shard, *args, pure=False)
                       for shard in _shards(timesteps, workers * max(1, int(shards_per_worker)))]
            records = client.gather(futures)
            per_dataset[ds_name] = json.loads(_core.reduce_records(
                records, metrics, int(seed), float(prune_mass), int(prune_topk)))
        results[name] = per_dataset
    return results
