"""NtInputs reads each topic's type once and again only when the topic is (re)announced: a value
is always labelled (and decoded) with the type it was sent under, also after a republish under
another type and for a topic announced before the inputs subscribed. Real loopback server."""

from __future__ import annotations

import ntcore
from loopback import free_port, start_server, stop_server, wait_for

from physics_core.adapters.events import Invalid
from physics_core.adapters.nt.inputs import INPUT_OPTIONS, InputSpec, NtInputs

TOPIC = "/Test/IMU/YawRate"


def _client(port: int) -> ntcore.NetworkTableInstance:
    inst = ntcore.NetworkTableInstance.create()
    inst.startClient4("nt-inputs-types-test")
    inst.setServer("127.0.0.1", port)
    return inst


def _drain_until(inputs: NtInputs, count: int) -> tuple[list, list]:
    events, raw = [], []

    def more() -> bool:
        e, r = inputs.drain()
        events.extend(e)
        raw.extend(r)
        return len(raw) >= count

    assert wait_for(more, 5.0), f"{TOPIC}: {len(raw)} values drained, expected {count}"
    return events, raw


def test_a_republish_under_another_type_relabels_the_values():
    port = free_port()
    server = start_server(port)
    client = _client(port)
    inputs = NtInputs(client, [InputSpec("yaw_rate", TOPIC)])
    try:
        assert wait_for(lambda: client.isConnected(), 5.0)
        pub = server.getDoubleTopic(TOPIC).publish(INPUT_OPTIONS)
        events, raw = [], []
        for i, value in enumerate((0.5, 0.25)):
            pub.set(value, 1_000_000 + i * 20_000)
            server.flush()
            more, more_raw = _drain_until(inputs, 1)
            events.extend(more)
            raw.extend(more_raw)
        assert [r.type_string for r in raw] == ["double", "double"]
        assert [e.value for e in events] == [0.5, 0.25]

        pub.close()
        server.flush()
        assert wait_for(lambda: client.getTopic(TOPIC).getTypeString() == "", 5.0)
        pub = server.getStringTopic(TOPIC).publish(INPUT_OPTIONS)
        pub.set("fast", 1_100_000)
        server.flush()
        events, raw = _drain_until(inputs, 1)
        assert [(r.type_string, r.payload) for r in raw] == [("string", "fast")]
        assert len(events) == 1 and isinstance(events[0].value, Invalid), events
        assert "string" in events[0].value.reason
        pub.close()
    finally:
        inputs.close()
        ntcore.NetworkTableInstance.destroy(client)
        stop_server(server)


def test_a_topic_announced_before_the_inputs_subscribed_is_labelled():
    port = free_port()
    server = start_server(port)
    client = _client(port)
    pub = server.getDoubleTopic(TOPIC).publish(INPUT_OPTIONS)
    holder = client.getTopic(TOPIC).genericSubscribe(INPUT_OPTIONS)  # so the client knows the topic
    inputs = None
    try:
        assert wait_for(lambda: client.getTopic(TOPIC).getTypeString() == "double", 5.0)
        inputs = NtInputs(client, [InputSpec("yaw_rate", TOPIC)])
        pub.set(1.5, 2_000_000)
        server.flush()
        events, raw = _drain_until(inputs, 1)
        assert [(r.type_string, r.payload) for r in raw] == [("double", 1.5)]
        assert [e.value for e in events] == [1.5]
    finally:
        if inputs is not None:
            inputs.close()
        del holder
        pub.close()
        ntcore.NetworkTableInstance.destroy(client)
        stop_server(server)
