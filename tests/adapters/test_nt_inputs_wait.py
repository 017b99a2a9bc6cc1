"""NtInputs.wait/wake: the loop wakes on every input value (repeats of one value included, as a
robot standing still sends them), on wake() from another thread, and times out otherwise; close()
leaves no poller behind. Real loopback server."""

from __future__ import annotations

import threading
import time

import ntcore
import pytest
from loopback import free_port, start_server, stop_server, wait_for

from physics_core.adapters.nt.inputs import INPUT_OPTIONS, InputSpec, NtInputs

TOPIC = "/Test/Power/BatteryVoltage"


@pytest.fixture
def rig():
    port = free_port()
    server = start_server(port)
    client = ntcore.NetworkTableInstance.create()
    inputs = NtInputs(client, [InputSpec("battery_voltage", TOPIC)])
    inputs.enable_wait()
    client.startClient4("nt-inputs-wait-test")
    client.setServer("127.0.0.1", port)
    pub = server.getDoubleTopic(TOPIC).publish(INPUT_OPTIONS)
    try:
        assert wait_for(lambda: client.isConnected(), 5.0)
        # the announcement may wake once; settle it
        while inputs.wait(0.05):
            inputs.drain()
        yield server, inputs, pub
    finally:
        pub.close()
        inputs.close()
        ntcore.NetworkTableInstance.destroy(client)
        stop_server(server)


def test_every_repeat_of_one_value_wakes_the_wait(rig):
    server, inputs, pub = rig
    drained = []
    for i in range(5):
        pub.set(12.5, 3_000_000 + i * 20_000)  # the same value every loop
        server.flush()
        assert inputs.wait(2.0), f"loop {i}: the wait was not woken by a repeated value"
        assert wait_for(lambda: drained.extend(inputs.drain()[1]) or len(drained) > i, 2.0)
    assert [(r.server_time_us, r.payload) for r in drained] == [(3_000_000 + i * 20_000, 12.5) for i in range(5)]


def test_no_value_times_out_and_wake_from_another_thread_wakes(rig):
    _, inputs, _ = rig
    started = time.monotonic()
    assert inputs.wait(0.05) is False
    assert time.monotonic() - started >= 0.04
    timer = threading.Timer(0.05, inputs.wake)
    timer.start()
    started = time.monotonic()
    assert inputs.wait(5.0) is True
    assert time.monotonic() - started < 2.0, "wake() did not end the wait"
    timer.join()


def test_wait_after_close_is_an_error_and_wake_is_harmless(rig):
    _, inputs, _ = rig
    inputs.close()
    inputs.wake()  # a stop request racing shutdown must not crash
    with pytest.raises(RuntimeError, match="enable_wait"):
        inputs.wait(0.01)


def test_wait_leaves_the_values_for_drain_and_drain_without_raw_gives_the_same_events(rig):
    server, inputs, pub = rig
    # the server announces the topic once it has the subscription: no value is sent before that
    assert wait_for(lambda: inputs.inst.getTopic(TOPIC).getTypeString() == "double", 5.0)
    for i in range(3):
        pub.set(11.0 + i, 4_000_000 + i * 20_000)
        server.flush()  # one robot loop each: values set between two sends are coalesced
        time.sleep(0.03)
    assert inputs.wait(2.0)
    events, raw = [], []

    def all_three() -> bool:
        more_events, more_raw = inputs.drain(keep_raw=False)
        events.extend(more_events)
        raw.extend(more_raw)
        return len(events) >= 3

    assert wait_for(all_three, 2.0), events
    assert raw == []
    assert [(e.key, e.timestamp_s, e.value) for e in events] == [
        ("battery_voltage", 4.0 + i * 0.02, 11.0 + i) for i in range(3)
    ]
