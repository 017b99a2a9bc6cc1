"""Sample-to-output latency, CPU per sample and memory of the service, on loopback.

Three processes, like a robot and its coprocessor: a robot-side NT server (a subprocess of this
script) publishing the simulated robot's inputs at 50 Hz and listening for answers; the service
(in this process, so its loop thread's CPU time can be read per frame); and a bare echo client (a
second subprocess) that republishes each pose's time at once, with the same subscriber options
and one flush, as the floor any NT client pays. The robot measures, on its own clock, from a
loop's capture time to the arrival of the service's ``SampleTimestamp`` for that loop, and to the
arrival of the echo.

Then the robot publishes as fast as the service keeps up (``--fast-rate``) and the service's
resident memory is read after 10,000 and after ``--samples`` samples.

    python bench/nt_latency.py                      # core only, then default extensions, 30 s each
    python bench/nt_latency.py --seconds 10 --samples 20000
    python bench/nt_latency.py --only core --samples 0   # one figure, no memory phase

Both configurations run the demo config against the same robot (drivetrain, IMU, power and
mechanism positions every loop): "core inputs only" with ``extensions=[]``, then the default
extensions (mass tree, identification, planning), which also runs the memory phase.

CPU per sample is the loop thread's ``time.thread_time()`` over each step that published a frame,
its wait included (``Service._cpu_ms``); the mean over the whole phase, read from the thread's CPU
clock, also counts the steps that published nothing (a loop split across drains).

Then the bare NT floor: the same robot with only a bare pyntcore client connected that does the
service's NT work and nothing else (the same inputs read, the same outputs set with values made
beforehand, one flush; ``floor_main``). Its CPU per sample is what any Python client of this
contract pays on the machine; the service's figure over it is Physics Core's own.

Targets: added latency over the echo <= 1 ms at p99 (issue 3); CPU per sample no more than 10%
above f02dd47's (issue 17, which retired issue 3's 0.3 ms at p99: the bare NT floor alone costs
about that here), so run this with the old code and the new in one session, close together;
memory after 100,000 samples within 5 MB of its value after 10,000. Figures are printed, never
asserted.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import threading
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))
from loopback import free_port, nt_client, start_server, stop_server  # noqa: E402


def _pct(values, q):
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(q * len(ordered)))] if ordered else float("nan")


def _rss_mb() -> float:
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024.0
    return float("nan")


# --- the robot side (a subprocess) ------------------------------------------------------------


def robot_main(args) -> int:
    import ntcore

    from physics_core.tools.demo import demo_config
    from physics_core.tools.sim_robot_publisher import DemoScenario, RobotPublisher, battery_model, robot_clock_us

    config = demo_config()
    server = start_server(args.port)
    robot = RobotPublisher(server, config)
    sent: dict[int, int] = {}  # capture time (us) -> nothing; arrivals below
    arrivals = {"service": {}, "echo": {}}
    lock = threading.Lock()
    opts = ntcore.PubSubOptions(sendAll=True, keepDuplicates=True, pollStorage=1000)
    subs = {
        "service": server.getDoubleTopic("/Catalyst/Physics/SampleTimestamp").subscribe(0.0, opts),
        "echo": server.getDoubleTopic("/Echo/SampleTimestamp").subscribe(0.0, opts),
    }

    def listener(kind):
        def on_value(event):
            now = ntcore._now()
            t_us = int(round(event.data.value.getDouble() * 1e6))
            with lock:
                arrivals[kind].setdefault(t_us, now)
        return on_value

    listeners = [
        ntcore.NetworkTableListener.createListener(sub, ntcore.EventFlags.kValueAll, listener(kind))
        for kind, sub in subs.items()
    ]
    ready = Path(args.ready)
    ready.write_text("ready")
    go = Path(args.go)
    while not go.exists():
        time.sleep(0.01)
    scenario = DemoScenario(config, repeat=True)
    phases = json.loads(go.read_text())
    results = {}
    start = time.monotonic()
    loops = 0
    for name, rate_hz, count in phases:
        period = 1.0 / rate_hz
        t_phase = time.monotonic()
        first = len(sent)
        for i in range(count):
            step = scenario.step()
            t_us = robot_clock_us()
            volts, amps = battery_model(step.sample)
            robot.publish(step.sample, t_us, battery_v=volts, current_a=amps)
            robot.publish_mechanisms(step.timestamp_s, t_us)
            server.flush()
            sent[t_us] = 0
            loops += 1
            delay = t_phase + (i + 1) * period - time.monotonic()
            if delay > 0:
                time.sleep(delay)
        time.sleep(0.5)
        with lock:
            keys = list(sent)[first:]
            results[name] = {
                kind: [(arrivals[kind][k] - k) / 1000.0 for k in keys if k in arrivals[kind]]
                for kind in arrivals
            }
            results[name]["sent"] = len(keys)
        Path(args.go + f".{name}.done").write_text("done")
    for listener_ in listeners:
        listener_.close()
    robot.close()
    Path(args.result).write_text(json.dumps({"phases": results, "seconds": time.monotonic() - start}))
    stop_server(server)
    return 0


# --- the bare echo client (a subprocess) --------------------------------------------------------


def echo_main(args) -> int:
    import ntcore

    from physics_core.adapters.nt.inputs import INPUT_OPTIONS

    with nt_client("echo", args.port) as inst:
        sub = inst.getTopic("/Catalyst/Swerve/Pose").genericSubscribe(INPUT_OPTIONS)
        pub = inst.getDoubleTopic("/Echo/SampleTimestamp").publish(ntcore.PubSubOptions(sendAll=True, keepDuplicates=True))
        wake = threading.Event()
        listener = ntcore.NetworkTableListener.createListener(sub, ntcore.EventFlags.kValueAll, lambda _e: wake.set())
        stop = Path(args.stop)
        while not stop.exists():
            wake.wait(0.1)
            wake.clear()
            offset = inst.getServerTimeOffset()
            for value in sub.readQueue():
                if value.type() == ntcore.NetworkTableType.kUnassigned or offset is None:
                    continue
                pub.set(value.server_time() / 1e6, value.server_time() - offset)
            inst.flush()
        listener.close()
        pub.close()
    return 0


# --- the bare NT floor (a subprocess) -----------------------------------------------------------


def _floor_writer(publisher, nt_type: str, value):
    """A setter for one output, its value made ready beforehand (a struct already packed): the
    floor pays only the NT call."""
    if nt_type.startswith("struct:"):
        payload = bytes.fromhex(value)
        return lambda t_us: publisher.setRaw(payload, t_us)
    setter = {"double": publisher.setDouble, "int": publisher.setInteger, "boolean": publisher.setBoolean,
              "string": publisher.setString, "string[]": publisher.setStringArray,
              "double[]": publisher.setDoubleArray}[nt_type]
    return lambda t_us: setter(value, t_us)


def floor_main(args) -> int:
    """The NT work the service does each robot loop and nothing else, in bare pyntcore: the same
    inputs subscribed with the same options, woken on the subscribers' handles, every queue read
    and every value's payload and time taken; once a loop's inputs are in (the service's settle
    rule), the same outputs set, with values made beforehand, and one flush. Its loop CPU per
    sample is what any Python client of this contract pays on this machine."""
    import wpiutil.sync as wpi_sync

    from physics_core.adapters.nt.inputs import INPUT_OPTIONS
    from physics_core.adapters.nt.outputs import OUTPUT_OPTIONS
    from physics_core.tools.daemon import LOOP_SETTLE_S

    plan = json.loads(Path(args.plan).read_text())
    with nt_client("floor", args.port) as inst:
        subs = [inst.getTopic(topic).genericSubscribe(INPUT_OPTIONS) for topic in plan["inputs"]]
        trigger = plan["inputs"].index(plan["trigger"])
        writers = [_floor_writer(inst.getTopic(topic).genericPublish(nt_type, OUTPUT_OPTIONS), nt_type, value)
                   for topic, nt_type, value in plan["outputs"]]
        handles = [sub._m_subHandle for sub in subs]
        cpu_ms: list[float] = []
        stop = Path(args.stop)
        last_loop: set[int] = set()
        settled = 0

        def drain(got: set[int]) -> int:
            stamp = 0
            for index, sub in enumerate(subs):
                queue = sub.readQueue()
                for value in queue:
                    value.value()
                    server_us = value.server_time()
                    if index == trigger:
                        stamp = server_us
                    got.add(index)
            return stamp

        while not stop.exists():
            started = time.thread_time()
            wpi_sync.waitForObjects(handles, 0.1)
            got: set[int] = set()
            stamp = drain(got)
            if trigger not in got:
                continue
            deadline = time.monotonic() + LOOP_SETTLE_S
            settled += not last_loop <= got
            while not last_loop <= got and time.monotonic() < deadline:
                wpi_sync.waitForObjects(handles, max(0.0, deadline - time.monotonic()))
                drain(got)
            last_loop = got
            local_us = max(1, stamp - (inst.getServerTimeOffset() or 0))
            for write in writers:
                write(local_us)
            inst.flush()
            cpu_ms.append((time.thread_time() - started) * 1000.0)
        Path(args.result).write_text(json.dumps({"cpu_ms": cpu_ms, "settled": settled}))
    return 0


# --- the service and the report (this process) -------------------------------------------------


def _start_robot(prefix: str, more_files: tuple[str, ...]):
    """The robot-side server subprocess on a free port, once it is ready: (this script's command
    line ending in that port, for the other roles; the hand-over files by name; the process)."""
    import tempfile

    work = Path(tempfile.mkdtemp(prefix=prefix))
    me = [sys.executable, os.path.abspath(__file__), "--port", str(free_port())]
    files = {k: str(work / k) for k in ("ready", "go", "stop", "result", *more_files)}
    robot = subprocess.Popen(me + ["--role", "robot", "--ready", files["ready"], "--go", files["go"], "--result", files["result"]])
    while not Path(files["ready"]).exists():
        time.sleep(0.05)
    return me, files, robot


def _floor_plan(service, values: list) -> dict:
    """What the floor client does: the service's input topics (the pose's arrival starts a loop)
    and, from the service's last frame, every output it published with a value ready to set."""
    from physics_core.adapters import structs
    from physics_core.adapters.nt.outputs import is_finite_value

    outputs = []
    for value in values:
        if not is_finite_value(value.nt_type, value.value):
            continue  # the service skips it too
        ready = value.value
        if value.nt_type.startswith("struct:"):
            ready = structs.ENCODERS[value.nt_type](ready).hex()
        elif value.nt_type in ("string[]", "double[]"):
            ready = list(ready)
        outputs.append((f"{service.outputs.root}/{value.suffix}", value.nt_type, ready))
    return {"inputs": [spec.topic for spec in service.inputs.specs],
            "trigger": service.config.input_topic("pose"), "outputs": outputs}


def _measure_floor(args, plan: dict) -> dict:
    """The robot at 50 Hz for the same loops with only the floor client connected: the floor's
    CPU per sample (``cpu_ms``, one figure per loop it answered) and the loops that waited for
    the rest of their inputs (``settled``)."""
    me, files, robot = _start_robot("nt-floor-", ("floor", "plan"))
    Path(files["plan"]).write_text(json.dumps(plan))
    floor = subprocess.Popen(me + ["--role", "floor", "--stop", files["stop"], "--plan", files["plan"],
                                   "--result", files["floor"]])
    time.sleep(2.0)  # connected and clock-synced, as the service's phase waits
    Path(files["go"]).write_text(json.dumps([["latency", 50.0, int(args.seconds * 50)]]))
    while not Path(files["go"] + ".latency.done").exists():
        time.sleep(0.05)
    Path(files["stop"]).write_text("stop")
    robot.wait(30)
    floor.wait(30)
    return json.loads(Path(files["floor"]).read_text())


def _measure(args, label: str, extensions, memory: bool) -> None:
    """One robot, echo and service trio: the 50 Hz latency phase, then (``memory``) the fast one."""
    from physics_core.tools.daemon import Service
    from physics_core.tools.demo import demo_config

    me, files, robot = _start_robot("nt-latency-", ("heartbeat",))
    echo = subprocess.Popen(me + ["--role", "echo", "--stop", files["stop"]])
    config = demo_config()
    service = Service(config, server="127.0.0.1", port=int(me[-1]), heartbeat_file=Path(files["heartbeat"]),
                      extensions=extensions)
    latency_loops = int(args.seconds * 50)
    fast_first = 10_000
    fast_rest = max(0, args.samples - fast_first - latency_loops)
    phases = [["latency", 50.0, latency_loops]]
    if memory:
        phases += [["memory10k", args.fast_rate, max(0, fast_first - latency_loops)],
                   ["memory", args.fast_rate, fast_rest]]
    rss = {}
    published_last: list = []
    publish = service._publish

    def keep_last(values, sample_s):  # the floor's outputs: the topics and values of a frame
        if sample_s is not None:  # (not an idle refresh's few health topics)
            published_last[:] = values
        publish(values, sample_s)

    service._publish = keep_last
    with service.run_in_thread():
        service.wait_connected(10.0)
        time.sleep(1.0)
        loop_clock = time.pthread_getcpuclockid(service.loop_thread_id)
        loop_cpu_s, frames_before = time.clock_gettime(loop_clock), service.frames_published
        Path(files["go"]).write_text(json.dumps(phases))
        latency_done = Path(files["go"] + ".latency.done")
        while not latency_done.exists():
            time.sleep(0.05)
        loop_cpu_s = time.clock_gettime(loop_clock) - loop_cpu_s
        phase_frames = service.frames_published - frames_before
        cpu = list(service._cpu_ms)[-latency_loops:]
        floor_plan = _floor_plan(service, published_last)
        settle = (service.settle_waits, service.frames_published)
        for name, _, _ in phases[1:]:
            done = Path(files["go"] + f".{name}.done")
            while not done.exists():
                time.sleep(0.1)
            rss[name] = (service.frames_published, _rss_mb())
        Path(files["stop"]).write_text("stop")
    robot.wait(30)
    echo.wait(30)
    result = json.loads(Path(files["result"]).read_text())
    lat = result["phases"]["latency"]
    svc, ech = lat["service"], lat["echo"]
    names = [e.name for e in service.extensions]
    print(f"{label} (extensions: {', '.join(names) or 'none'}):")
    print(f"  {lat['sent']} loops at 50 Hz on loopback; answers received: service {len(svc)}, echo {len(ech)}; "
          f"frames that waited for the rest of their loop: {settle[0]} of {settle[1]}")
    print(f"  sample-to-output latency, service: median {statistics.median(svc):.3f} ms, p99 {_pct(svc, 0.99):.3f} ms")
    print(f"  the same for a bare echo client:   median {statistics.median(ech):.3f} ms, p99 {_pct(ech, 0.99):.3f} ms")
    added_p99 = _pct(svc, 0.99) - _pct(ech, 0.99)
    print(f"  added over the echo: median {statistics.median(svc) - statistics.median(ech):+.3f} ms, "
          f"p99 {added_p99:+.3f} ms (target <= 1 ms at p99: {added_p99 / 1.0:.2f}x the target)")
    cpu_p99 = _pct(cpu, 0.99)
    print(f"  service CPU per sample (loop thread): median {statistics.median(cpu):.3f} ms, "
          f"p99 {cpu_p99:.3f} ms (budget: within 10% of f02dd47's, run both in one session)")
    print(f"  loop thread CPU over the phase: {loop_cpu_s * 1000.0 / max(1, phase_frames):.3f} ms per frame "
          f"({phase_frames} frames; every step: drains that completed no loop, the settle waits, idle refreshes)")
    floor = _measure_floor(args, floor_plan)
    floor_cpu = floor["cpu_ms"]
    floor_p99 = _pct(floor_cpu, 0.99)
    print(f"  the bare NT floor (the same inputs read, the same {len(floor_plan['outputs'])} outputs set and one flush, "
          f"no Physics Core code; {len(floor_cpu)} loops, {floor['settled']} waited for the rest of theirs): CPU per sample median {statistics.median(floor_cpu):.3f} ms, "
          f"p99 {floor_p99:.3f} ms; "
          f"the service over it: median {statistics.median(cpu) - statistics.median(floor_cpu):+.3f} ms, "
          f"p99 {cpu_p99 - floor_p99:+.3f} ms")
    if memory:
        (n10, m10), (n_end, m_end) = rss["memory10k"], rss["memory"]
        print(f"  resident memory after {n10} samples {m10:.1f} MB, after {n_end} samples {m_end:.1f} MB "
              f"({m_end - m10:+.1f} MB; target within 5 MB)")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=30.0, help="each 50 Hz latency phase (s)")
    parser.add_argument("--samples", type=int, default=100_000, help="samples before the last memory reading")
    parser.add_argument("--fast-rate", type=float, default=400.0, help="publish rate of the memory phase (Hz)")
    parser.add_argument("--only", choices=("core", "default"), help="measure one configuration only")
    parser.add_argument("--role", choices=("robot", "echo", "floor"), help=argparse.SUPPRESS)
    parser.add_argument("--plan", help=argparse.SUPPRESS)
    parser.add_argument("--port", type=int, help=argparse.SUPPRESS)
    parser.add_argument("--ready", help=argparse.SUPPRESS)
    parser.add_argument("--go", help=argparse.SUPPRESS)
    parser.add_argument("--stop", help=argparse.SUPPRESS)
    parser.add_argument("--result", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.role == "robot":
        return robot_main(args)
    if args.role == "echo":
        return echo_main(args)
    if args.role == "floor":
        return floor_main(args)

    from physics_core.tools import logging_setup

    logging_setup.configure("error")
    if args.only != "default":
        _measure(args, "core inputs only", [], memory=False)
    if args.only != "core":
        _measure(args, "demo config, default extensions", None, memory=args.samples > 0)
    return 0


if __name__ == "__main__":
    sys.exit(main())
