# A coprocessor stand-in for deploy/check.sh: Debian 12 with systemd as PID 1, and Physics Core
# installed the way docs/install-coprocessor.md says (sections 2-4; `sudo` dropped, as the build
# runs as root; the repository copy is the build context instead of a `git clone`). Run with
#   docker run --cap-add SYS_ADMIN --tmpfs /run --tmpfs /run/lock -v /sys/fs/cgroup:/sys/fs/cgroup:ro
FROM python:3.11-slim-bookworm

RUN apt-get update \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends systemd systemd-sysv dbus \
 && rm -rf /var/lib/apt/lists/*

# 1. The system packages (this stand-in is x86_64, so the guide's x86_64 line: libgomp1 libquadmath0)
# and 2. Python, the service user and the virtual environment
RUN apt-get update \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends libgomp1 libquadmath0 \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends python3-venv git libatomic1 libgomp1 \
 && rm -rf /var/lib/apt/lists/*
RUN useradd --system --no-create-home --shell /usr/sbin/nologin physics-core
COPY . /root/physics-core
RUN python3 -m venv /opt/physics-core/venv \
 && /opt/physics-core/venv/bin/pip install --no-cache-dir /root/physics-core \
 && cp -r /root/physics-core/docs /opt/physics-core/docs \
 && /opt/physics-core/venv/bin/physics-core --version

# 3. The config in /etc/physics-core (the check's robot: mechanisms and planning; check.sh sets the port)
RUN install -d -o root -g root -m 0755 /etc/physics-core \
 && install -o root -g root -m 0644 /root/physics-core/deploy/check-robot.toml /etc/physics-core/robot.toml \
 && /opt/physics-core/venv/bin/physics-core check-config /etc/physics-core/robot.toml

# 4. Install and enable the unit (`systemctl enable` without --now: no systemd runs during a build;
# check.sh does `systemctl start`)
RUN cp /root/physics-core/systemd/physics-core.service /etc/systemd/system/ \
 && systemd-analyze verify /etc/systemd/system/physics-core.service \
 && systemctl enable physics-core

STOPSIGNAL SIGRTMIN+3
CMD ["/lib/systemd/systemd"]
