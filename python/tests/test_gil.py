"""predict() and step() release the GIL: another Python thread runs meanwhile."""
import threading
import time

import numpy as np

import trajrt


def test_second_thread_progresses_during_predict(predictor, eth_scene):
    start = time.perf_counter()
    predictor.predict(eth_scene, 10, most_likely=False, num_samples=2000, seed=1)
    one = time.perf_counter() - start
    rounds = max(1, int(0.5 / one) + 1)  # at least half a second of predicting

    ticks = []
    done = threading.Event()

    def predict_for_a_while():
        for _ in range(rounds):
            predictor.predict(eth_scene, 10, most_likely=False, num_samples=2000, seed=1)
        done.set()

    worker = threading.Thread(target=predict_for_a_while)
    t0 = time.perf_counter()
    worker.start()
    while not done.is_set():
        ticks.append(time.perf_counter())
        time.sleep(0.001)
    worker.join()
    elapsed = time.perf_counter() - t0
    # Holding the GIL through predict would stall this loop for whole predict() calls: it
    # could tick only between them (about once per round). Released, it ticks every
    # millisecond or so throughout.
    assert len(ticks) >= 5 * rounds + 20, (len(ticks), rounds, one, elapsed)


def test_threads_sharing_a_predictor_take_turns(predictor, eth_scene):
    ref = predictor.predict(eth_scene, 960, all_modes=True, num_samples=50, seed=4)
    results = [None] * 4

    def run(i):
        results[i] = predictor.predict(eth_scene, 960, all_modes=True, num_samples=50, seed=4)

    threads = [threading.Thread(target=run, args=(i,)) for i in range(4)]
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    for out in results:
        np.testing.assert_array_equal(out.modes, ref.modes)
        np.testing.assert_array_equal(out.samples, ref.samples)
