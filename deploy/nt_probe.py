"""Read the daemon's outputs as robot code would, for deploy/check.sh: an NT4 client on
127.0.0.1 that waits for every named topic under the output root to carry a value.

    python deploy/nt_probe.py PORT --timeout-s 60 [--expect-absent Mass/CenterOfMass ...]

Prints one JSON object: seconds until ``Health/Healthy`` was true (null if never; also from
``--since-epoch-s``, the moment the service's ``docker run`` began, when given), the topics
seen and missing, ``Health/Status`` and ``Health/DegradedInputs`` as last read, and the centre of
mass. Exits 0 when healthy and every expected topic arrived and no ``--expect-absent`` one did.
"""

from __future__ import annotations

import argparse
import json
import struct
import sys
import time

import ntcore

ROOT = "/Catalyst/Physics"
EXPECTED = (
    "Health/Healthy",
    "Mass/CenterOfMass",
    "Constraints/SpeedScale",
    "Launch/Pose",
    "Launch/Velocity",
    "Launch/DelaySeconds",
    "Launch/Confidence",
    "Launch/MissRadiusMeters",
)


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("port", type=int)
    parser.add_argument("--timeout-s", type=float, default=60.0)
    parser.add_argument("--expect-absent", nargs="*", default=[], help="topics that must NOT be published")
    parser.add_argument("--settle-s", type=float, default=3.0, help="how long to keep watching absent topics")
    parser.add_argument("--since-epoch-s", type=float, help="also report Health/Healthy's time after this Unix time (the docker run)")
    args = parser.parse_args(argv)

    inst = ntcore.NetworkTableInstance.create()
    inst.startClient4("physics-core-deploy-check")
    inst.setServer("127.0.0.1", args.port)
    names = list(dict.fromkeys([*EXPECTED, *args.expect_absent, "Health/Status", "Health/DegradedInputs"]))
    subscribers = {name: inst.getTopic(f"{ROOT}/{name}").genericSubscribe() for name in names}
    start_s = time.monotonic()
    healthy_after_s = None
    healthy_at_epoch_s = None
    try:
        while time.monotonic() - start_s < args.timeout_s:
            values = {name: sub.get() for name, sub in subscribers.items()}
            seen = {name for name, value in values.items() if value.type() != ntcore.NetworkTableType.kUnassigned}
            healthy = "Health/Healthy" in seen and values["Health/Healthy"].getBoolean() is True
            if healthy and healthy_after_s is None:
                healthy_after_s = time.monotonic() - start_s
                healthy_at_epoch_s = time.time()
            if healthy_after_s is not None and set(EXPECTED) <= seen and time.monotonic() - start_s - healthy_after_s >= args.settle_s:
                break
            time.sleep(0.1)
        values = {name: sub.get() for name, sub in subscribers.items()}
        seen = {name for name, value in values.items() if value.type() != ntcore.NetworkTableType.kUnassigned}
        report = {
            "healthy_after_s": None if healthy_after_s is None else round(healthy_after_s, 2),
            "seen": sorted(seen & set(EXPECTED)),
            "missing": sorted(set(EXPECTED) - seen),
            "published_but_expected_absent": sorted(seen & set(args.expect_absent)),
            "status": values["Health/Status"].getString() if "Health/Status" in seen else None,
            "degraded_inputs": list(values["Health/DegradedInputs"].getStringArray()) if "Health/DegradedInputs" in seen else None,
        }
        if args.since_epoch_s is not None and healthy_at_epoch_s is not None:
            report["healthy_after_docker_run_s"] = round(healthy_at_epoch_s - args.since_epoch_s, 2)
        if "Mass/CenterOfMass" in seen:
            report["center_of_mass_m"] = [round(v, 4) for v in struct.unpack("<3d", values["Mass/CenterOfMass"].getRaw())]
    finally:
        ntcore.NetworkTableInstance.destroy(inst)
    print(json.dumps(report))
    wanted_missing = set(EXPECTED) - set(args.expect_absent) - seen
    ok = healthy_after_s is not None and not wanted_missing and not report["published_but_expected_absent"]
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
