"""Long computations: the GIL is released, Ctrl-C and callback exceptions stop them."""

import os
import signal
import threading
import time

import pytest

import flexarm


def long_scenario():
    """The paper's run on DOP853: ≈ 2 s on a 2-core machine, 12 stick/slip switches."""
    s = flexarm.Scenario.paper()
    s["simulation.integrator"] = "dop853"
    return s


def test_keyboard_interrupt_from_the_progress_callback():
    s = long_scenario()
    calls = []

    def progress(t):
        calls.append(t)
        raise KeyboardInterrupt

    started = time.perf_counter()
    with pytest.raises(KeyboardInterrupt):
        flexarm.simulate(s, progress=progress)
    assert len(calls) == 1
    assert time.perf_counter() - started < 5.0
    # Nothing is left half-done: the scenario and the package work on.
    assert s == long_scenario()
    assert len(flexarm.simulate(flexarm.Scenario.paper())) == 5001


def test_any_exception_of_the_callback_propagates():
    class Stop(Exception):
        pass

    def progress(t):
        if t > 1.0:
            raise Stop(t)

    with pytest.raises(Stop):
        flexarm.simulate(flexarm.Scenario.paper(), progress=progress)


def sigint_after(seconds):
    timer = threading.Timer(seconds, os.kill, (os.getpid(), signal.SIGINT))
    timer.start()
    return timer


def test_ctrl_c_interrupts_a_long_simulate():
    # The signal is seen at the next progress report (a stick/slip switch): raised by
    # the library's callback path through Python::check_signals.
    timer = sigint_after(0.05)
    started = time.perf_counter()
    try:
        with pytest.raises(KeyboardInterrupt):
            flexarm.simulate(long_scenario())
    finally:
        timer.cancel()
    assert time.perf_counter() - started < 10.0


def test_ctrl_c_interrupts_a_run_of_one_long_phase():
    # No friction: one phase of 10 s on DOP853 (seconds of work). The library reports
    # progress within a phase every 0.1 s of wall time, where Ctrl-C is seen.
    d = flexarm.Scenario.paper().to_dict()
    d.pop("friction")
    d["simulation"]["integrator"] = "dop853"
    s = flexarm.Scenario.from_dict(d)
    timer = sigint_after(0.2)
    started = time.perf_counter()
    try:
        with pytest.raises(KeyboardInterrupt):
            flexarm.simulate(s)
    finally:
        timer.cancel()
    assert time.perf_counter() - started < 1.5


def test_ctrl_c_interrupts_a_long_sweep():
    s = flexarm.Scenario.paper()
    speeds = [-0.2 - 0.01 * i for i in range(400)]  # ≈ 400 × 50 ms of simulations
    timer = sigint_after(0.3)
    started = time.perf_counter()
    try:
        with pytest.raises(KeyboardInterrupt):
            flexarm.sweep(s, {"object.velocity.1": speeds}, simulate=True)
    finally:
        timer.cancel()
    assert time.perf_counter() - started < 5.0
    # The next sweep runs normally.
    rows = flexarm.sweep(s, {"object.velocity.1": speeds[:3]})
    assert rows["point"].tolist() == [0, 1, 2]


def test_the_gil_is_released_while_simulating():
    # Python code runs in this thread while another one simulates.
    s = long_scenario()
    done = threading.Event()
    worker = threading.Thread(target=lambda: (flexarm.simulate(s), done.set()))
    worker.start()
    spins = 0
    while not done.is_set():
        spins += 1
        time.sleep(0)
    worker.join()
    assert spins > 1000


def test_two_simulations_run_at_once():
    # Each run's progress reports (12 stick/slip switches, the end) fall within the
    # other's: with the GIL held, one run would end before the other began.
    s = long_scenario()
    times = {0: [], 1: []}

    def run(k):
        flexarm.simulate(s, progress=lambda t: times[k].append(time.perf_counter()))

    threads = [threading.Thread(target=run, args=(k,)) for k in (0, 1)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    a, b = times[0], times[1]
    assert len(a) >= 12 and len(b) >= 12
    assert max(a[0], b[0]) < min(a[-1], b[-1]), "the two runs did not overlap"


@pytest.mark.skipif((os.cpu_count() or 1) < 2, reason="needs two cores")
def test_two_threads_finish_faster_than_one_after_the_other():
    s = long_scenario()
    s["simulation.duration"] = 4.0

    def one():
        flexarm.simulate(s)

    def attempt():
        started = time.perf_counter()
        one()
        one()
        serial = time.perf_counter() - started
        threads = [threading.Thread(target=one) for _ in range(2)]
        started = time.perf_counter()
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        return time.perf_counter() - started, serial

    tries = [attempt() for _ in range(3)]
    if any(parallel < 0.85 * serial for parallel, serial in tries):
        return
    # Without a second idle core (other processes running) nothing can be faster.
    if os.getloadavg()[0] > (os.cpu_count() or 1) - 0.5:
        pytest.skip(f"the machine is busy (load {os.getloadavg()[0]:.1f}): {tries}")
    pytest.fail(f"two threads were not faster than one after the other: {tries}")
