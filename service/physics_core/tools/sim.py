"""``physics-core sim``: the demo's simulated robot alone, as an NT4 server.

Robot-free testing of robot-side code and of ``physics-core run`` (or ``docker run``) against a
"robot": it publishes every input of the config (default: the demo's robot) at 50 Hz, repeating
the demo's script (a slipping wheel, a hit, a camera blackout) until SIGTERM or Ctrl-C. It
listens on 127.0.0.1 unless ``--listen`` says otherwise (``--listen 0.0.0.0`` for a container on
a bridge network).
"""

from __future__ import annotations

import argparse

import ntcore
import structlog

from physics_core.tools.stop_signals import StopOnSignal

log = structlog.get_logger(component="sim")  # lazy: bound at first use, after logging_setup.configure


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--port", type=int, default=5810, metavar="N", help="the NT4 port to serve (default 5810)")
    parser.add_argument("--config", metavar="FILE", help="publish the inputs this config names (default: the demo robot)")
    parser.add_argument("--listen", default="127.0.0.1", metavar="ADDRESS",
                        help="the address to listen on (default 127.0.0.1; 0.0.0.0 for every interface)")
    parser.add_argument("--seed", type=int, default=20260805, metavar="N", help="the simulator's noise seed")


def run(args: argparse.Namespace) -> int:
    from physics_core.config import load_config
    from physics_core.errors import ConfigurationError
    from physics_core.tools import logging_setup
    from physics_core.tools.demo import demo_config
    from physics_core.tools.sim_robot_publisher import DemoScenario, RobotPublisher, play, robot_clock_us

    if not 1 <= args.port <= 65535:
        print(f"--port: must be from 1 to 65535, got {args.port}")
        return 2
    try:
        config = load_config(args.config) if args.config else demo_config()
    except ConfigurationError as error:
        print(str(error))
        return 2
    logging_setup.configure("info")
    stop = StopOnSignal().install()
    server = ntcore.NetworkTableInstance.create()
    server.startServer("", args.listen, 0, args.port)
    robot = RobotPublisher(server, config)
    log.info("sim_started", listen=args.listen, port=args.port, config=config.source,
             inputs=robot.input_topics(),
             cameras=[c.topic for c in config.vision])
    scenario = DemoScenario(config, seed=args.seed, repeat=True)

    def narrate(step, _t_us) -> None:
        if step.event:
            log.info("sim_event", t_s=round(step.timestamp_s, 2), what=step.event)

    try:
        play(scenario, robot, base_us=robot_clock_us(), stop_event=stop, on_step=narrate)
    finally:
        stop.log_request(log)
        robot.close()
        server.stopServer()
        ntcore.NetworkTableInstance.destroy(server)
        log.info("sim_stopped")
    return 0
