# Physics Core in a container: `docker run --network host` beside a robot simulation (docs/docker.md).
# Debian 12 slim: glibc 2.36 >= the 2.35 the robotpy wheels need; never Alpine (no musllinux wheels).
FROM python:3.11-slim-bookworm

ENV PYTHONDONTWRITEBYTECODE=1 \
    PYTHONUNBUFFERED=1 \
    PIP_NO_CACHE_DIR=1 \
    PIP_DISABLE_PIP_VERSION_CHECK=1

# What the wheels link at run time and a slim base leaves out: libgomp1 (Pinocchio's OpenMP, for the
# mass tree and planning), libatomic1 (robotpy's aarch64 ntcore) and, on amd64, libquadmath0 (the
# bundled Boost charconv and locale; aarch64 has no libquadmath). The ldd check below names any other.
RUN packages="libgomp1 libatomic1" \
 && if [ "$(dpkg --print-architecture)" = amd64 ]; then packages="$packages libquadmath0"; fi \
 && apt-get update \
 && apt-get install -y --no-install-recommends $packages \
 && rm -rf /var/lib/apt/lists/*

RUN useradd --system --uid 10001 --create-home --home-dir /var/lib/physics-core physics-core \
 && mkdir -p /run/physics-core /var/lib/physics-core/recordings \
 && chown physics-core:physics-core /run/physics-core /var/lib/physics-core/recordings

WORKDIR /app
COPY pyproject.toml README.md ./
COPY service ./service
COPY deploy/check_shared_libraries.py ./deploy/
# Every dependency is a wheel on amd64 and arm64: no compiler needed. The build fails if a shared
# object in those wheels needs a library the image lacks ("not found" from ldd).
RUN pip install . \
 && python deploy/check_shared_libraries.py
COPY config/default.toml /etc/physics-core/robot.toml

USER physics-core
WORKDIR /var/lib/physics-core

# The loop touches this file every second; the same signal as the systemd watchdog.
HEALTHCHECK --interval=10s --timeout=3s --start-period=20s --retries=3 \
  CMD ["python", "-m", "physics_core.tools.healthcheck", "/run/physics-core/heartbeat", "--max-age", "5"]

ENTRYPOINT ["physics-core"]
CMD ["run", "--config", "/etc/physics-core/robot.toml"]
