#!/usr/bin/env bash
# The deployment check (issue 16): the three ways a team deploys Physics Core, run for real.
#
#   sudo bash deploy/check.sh [docker] [systemd] [arm64]      (default: all three)
#
#   docker   builds the image (Dockerfile) and, for the before/after of the libgomp fix, the
#            image from before it; runs `physics-core sim` in one container and the service in
#            another on the host network with deploy/check-robot.toml (mechanisms, planning,
#            launch); reads Health/Healthy, Mass/CenterOfMass, Constraints/SpeedScale and the
#            Launch topics over NT from the host; waits for the HEALTHCHECK; `docker stop` exits 0.
#   systemd  installs the package and systemd/physics-core.service in a container whose PID 1 is
#            systemd, as docs/install-coprocessor.md says; start, status text, watchdog restart of a
#            stopped (SIGSTOP) main process, clean stop, and each hardening setting in force.
#   arm64    a Debian 12 arm64 root under qemu-user emulation: pip install, `physics-core demo`,
#            `validate --json` compared with x86 scenario for scenario, the core and mass-tree tests;
#            and the Dockerfile built for linux/arm64 (with the engine), demo and validate in it.
#
# Needs root, Debian's apt (docker.io, debootstrap, qemu-user-static, binfmt-support are installed
# when missing) and the package index; no image registry (the base image is a stand-in built from
# Debian packages, see make_base_image). Never part of .ci/run or the default pytest run. Where a
# part cannot run here it prints "skipped: <reason>" and the check still exits 0; a part that runs
# and fails makes it exit 1. Debian roots, the docker data and a host venv are cached under
# $PHYSICS_CORE_DEPLOY_CACHE (default /var/cache/physics-core-deploy) so a rerun is quicker;
# PHYSICS_CORE_DEPLOY_KEEP=1 keeps the run's logs (build, containers, probes) and says where.
set -uo pipefail

REPO=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
CACHE=${PHYSICS_CORE_DEPLOY_CACHE:-/var/cache/physics-core-deploy}
MIRROR=${PHYSICS_CORE_DEPLOY_MIRROR:-http://deb.debian.org/debian}
BEFORE_FIX=f02dd47          # the last commit whose Dockerfile lacked libgomp1/libatomic1
IMAGE=physics-core-image:check
IMAGE_BEFORE=physics-core-image:before-libgomp
BASE_TAG=python:3.11-slim-bookworm
PY_PACKAGES=python3,python3-venv,python3-pip,ca-certificates
PARTS=("$@")
[ ${#PARTS[@]} -eq 0 ] && PARTS=(docker systemd arm64)

WORK=$(mktemp -d /tmp/physics-core-deploy-check.XXXXXX)
SUMMARY=$WORK/summary
FAILED=0
STARTED_DOCKERD=""
MOUNTED=()
CONTAINERS=()
: >"$SUMMARY"

log() { printf '[check %s] %s\n' "$(date -u +%H:%M:%S)" "$*"; }
result() { printf '%s\n' "$*" | tee -a "$SUMMARY"; }
pass() { result "PASS  $*"; }
fail() { result "FAIL  $*"; FAILED=1; }
skip() { result "skipped: $*"; }
now_s() { date +%s.%N; }
since_s() { awk -v a="$1" -v b="$(now_s)" 'BEGIN { printf "%.1f", b - a }'; }

cleanup() {
	local c m
	for c in "${CONTAINERS[@]}"; do docker rm -f "$c" >/dev/null 2>&1; done
	# Each rebuild leaves the previous images untagged; with the vfs driver every layer is a full
	# copy, so without this a few reruns fill the disk.
	if [ -n "$STARTED_DOCKERD" ]; then
		docker image prune -f >/dev/null 2>&1
		docker builder prune -f >/dev/null 2>&1
	fi
	for ((m = ${#MOUNTED[@]} - 1; m >= 0; m--)); do umount -l "${MOUNTED[m]}" 2>/dev/null; done
	if [ -n "$STARTED_DOCKERD" ]; then
		kill "$STARTED_DOCKERD" 2>/dev/null
		for _ in $(seq 1 50); do kill -0 "$STARTED_DOCKERD" 2>/dev/null || break; sleep 0.2; done
	fi
	if [ -n "${PHYSICS_CORE_DEPLOY_KEEP:-}" ]; then echo "logs kept in $WORK"; else rm -rf "$WORK"; fi
}
trap cleanup EXIT
trap "exit 130" INT TERM

# --- what the machine has -----------------------------------------------------------------------

# ensure_packages PKG...: install the Debian packages that are missing; false if apt cannot.
ensure_packages() {
	local missing=() p
	for p in "$@"; do dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'ok installed' || missing+=("$p"); done
	[ ${#missing[@]} -eq 0 ] && return 0
	command -v apt-get >/dev/null || return 1
	log "apt-get install ${missing[*]}"
	{ apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${missing[@]}"; } >"$WORK/apt.log" 2>&1 \
		|| { tail -n 5 "$WORK/apt.log"; return 1; }
}

# make_root ARCH NAME: a cached Debian 12 minbase root with Python, at $CACHE/NAME.
make_root() {
	local arch=$1 root=$CACHE/$2 t0
	[ -x "$root/usr/bin/python3" ] && { log "$2: cached"; return 0; }
	rm -rf "$root.tmp"
	log "$2: debootstrap --arch=$arch --variant=minbase bookworm (+ $PY_PACKAGES)"
	t0=$(now_s)
	debootstrap --arch="$arch" --variant=minbase --include="$PY_PACKAGES" bookworm "$root.tmp" "$MIRROR" \
		>"$WORK/debootstrap-$2.log" 2>&1 || { tail -n 5 "$WORK/debootstrap-$2.log"; return 1; }
	mv "$root.tmp" "$root"
	log "$2: made in $(since_s "$t0") s"
}

# --- the Docker engine and the base image -------------------------------------------------------

start_docker() {
	if docker info >/dev/null 2>&1; then log "using the running Docker engine"; return 0; fi
	ensure_packages docker.io || { echo "apt-get install docker.io failed"; return 1; }
	mkdir -p "$CACHE/docker"
	log "dockerd --storage-driver=vfs --iptables=false --bridge=none (data under $CACHE/docker)"
	dockerd --storage-driver=vfs --iptables=false --bridge=none --data-root "$CACHE/docker" \
		--pidfile "$WORK/dockerd.pid" >"$WORK/dockerd.log" 2>&1 &
	STARTED_DOCKERD=$!
	for _ in $(seq 1 60); do
		docker info >/dev/null 2>&1 && return 0
		kill -0 "$STARTED_DOCKERD" 2>/dev/null || break
		sleep 0.5
	done
	tail -n 5 "$WORK/dockerd.log"
	STARTED_DOCKERD=""
	return 1
}

# The official python:3.11-slim-bookworm cannot be pulled here (no registry), so one with the same
# tag is made from Debian's own packages: Debian 12's python3 is 3.11, as in the official image;
# pip may install into it (no EXTERNALLY-MANAGED), `python` and `pip` are on PATH in /usr/local/bin,
# and nothing else is added (no libgomp1, no libatomic1: the slim image has neither). An image
# already under that tag (the real one, pulled) is used as it is.
make_base_image() {
	if docker image inspect "$BASE_TAG" >/dev/null 2>&1; then
		log "$BASE_TAG: present ($(docker image inspect -f '{{index .Config.Labels "physics-core.stand-in"}}' "$BASE_TAG" 2>/dev/null | grep -q . && echo stand-in || echo as pulled))"
		return 0
	fi
	import_stand_in amd64 "$BASE_TAG"
}

# import_stand_in ARCH TAG: the stand-in for ARCH from its cached root, imported as TAG.
import_stand_in() {
	local arch=$1 tag=$2 root=$CACHE/base-$1-bookworm
	make_root "$arch" "base-$arch-bookworm" || return 1
	rm -f "$root"/usr/lib/python3*/EXTERNALLY-MANAGED
	ln -sf /usr/bin/python3 "$root/usr/local/bin/python"
	ln -sf /usr/bin/pip3 "$root/usr/local/bin/pip"
	cp /etc/ssl/certs/ca-certificates.crt "$root/etc/ssl/certs/ca-certificates.crt"
	rm -rf "$root"/var/lib/apt/lists/* "$root"/var/cache/apt/archives/*.deb
	if [ "$arch" = "$(dpkg --print-architecture)" ]; then
		log "$tag: docker import of the $arch stand-in"
		tar -C "$root" -c . | docker import \
			--change 'ENV LANG=C.UTF-8' \
			--change 'ENV PATH=/usr/local/bin:/usr/local/sbin:/usr/sbin:/usr/bin:/sbin:/bin' \
			--change 'LABEL physics-core.stand-in=debootstrap-minbase-bookworm' \
			--change 'CMD ["python3"]' - "$tag" >/dev/null
	else
		# docker import would label it with the host's architecture (its --platform needs an
		# experimental engine), so a docker load archive says arm64 itself; same ENV, CMD, label.
		log "$tag: docker load of the $arch stand-in"
		tar -C "$root" -c . | python3 "$REPO/deploy/docker_archive.py" "$arch" "$tag" \
			physics-core.stand-in=debootstrap-minbase-bookworm | docker load >/dev/null
	fi
}

# arm64_image: the Dockerfile built for linux/arm64 (emulated RUN steps) against an arm64 stand-in,
# run there: the ldd step passes, demo and validate as in the arm64 root. The amd64 stand-in's tag
# is put back after.
arm64_image() {
	local amd64_id t0 code
	amd64_id=$(docker image inspect -f '{{.Id}}' "$BASE_TAG" 2>/dev/null)
	docker image inspect physics-core-stand-in:arm64 >/dev/null 2>&1 \
		|| import_stand_in arm64 physics-core-stand-in:arm64 || { fail "arm64 image: no arm64 stand-in"; return; }
	docker tag physics-core-stand-in:arm64 "$BASE_TAG"
	log "building $IMAGE-arm64 (--platform linux/arm64, RUN steps emulated)"
	t0=$(now_s)
	docker_build --network host --platform linux/arm64 -t "$IMAGE-arm64" "$REPO" >"$WORK/build-arm64.log" 2>&1
	code=$?
	if [ -n "$amd64_id" ]; then docker tag "$amd64_id" "$BASE_TAG"; else docker rmi "$BASE_TAG" >/dev/null 2>&1; fi
	if [ $code != 0 ]; then
		fail "arm64 image: docker build --platform linux/arm64: $(tail -n 5 "$WORK/build-arm64.log")"
		return
	fi
	pass "arm64 image: built in $(since_s "$t0") s, $(( $(docker image inspect -f '{{.Size}}' "$IMAGE-arm64") / 1000000 )) MB, $(docker image inspect -f '{{.Architecture}}' "$IMAGE-arm64"); $(grep -o 'shared libraries: all found for [0-9]* shared objects' "$WORK/build-arm64.log" | head -1 | grep . || echo 'the ldd step cached from an earlier build of the same files')"
	t0=$(now_s)
	# --network host, as docs/docker.md runs the image: on this engine's loopback-only default
	# network (--bridge=none) the emulated demo's client did not reach its own server within 10 s.
	if docker run --rm --platform linux/arm64 --network host "$IMAGE-arm64" demo >"$WORK/arm64-image-demo.log" 2>&1; then
		pass "arm64 image: physics-core demo exits 0 in $(since_s "$t0") s: $(grep '^done' "$WORK/arm64-image-demo.log" | cut -c1-160)"
	else
		fail "arm64 image: demo: $(tail -n 3 "$WORK/arm64-image-demo.log")"
	fi
	docker run --rm --platform linux/arm64 "$IMAGE-arm64" validate --json >"$WORK/validate-arm64-image.json" 2>/dev/null
	if "$1" "$REPO/deploy/compare_validate.py" "$WORK/validate-x86.json" "$WORK/validate-arm64-image.json" >"$WORK/compare-image.log" 2>&1; then
		pass "arm64 image: validate --json equals x86: $(tail -n 1 "$WORK/compare-image.log")"
	else
		fail "arm64 image: validate --json differs from x86: $(head -n 5 "$WORK/compare-image.log")"
	fi
}

# --- part 1: the image --------------------------------------------------------------------------

# docker_build ARGS...: BuildKit where the client has it (no container and no full copy of the
# image per ENV/USER/CMD step, which with the vfs driver is most of a legacy build's time):
# buildx, or docker.io's own 20.10 client, which has BuildKit built in; else the legacy builder.
docker_build() {
	if docker buildx version >/dev/null 2>&1; then
		docker buildx build --load --progress=plain "$@"
	elif /usr/bin/docker version --format '{{.Client.Version}}' 2>/dev/null | grep -q '^20\.'; then
		DOCKER_BUILDKIT=1 /usr/bin/docker build --progress=plain "$@"
	else
		DOCKER_BUILDKIT=0 docker build "$@"
	fi
}

free_port() { python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'; }

# host_python: a venv on the host with this package (the NT client, and x86's validate).
host_python() {
	local venv=$CACHE/host-venv
	if [ ! -x "$venv/bin/python" ]; then
		ensure_packages python3-venv >/dev/null || return 1
		python3 -m venv "$venv" || return 1
	fi
	"$venv/bin/pip" install -q "$REPO" >"$WORK/host-venv.log" 2>&1 || { tail -n 5 "$WORK/host-venv.log" >&2; return 1; }
	echo "$venv/bin/python"
}

# run_pair IMAGE NAME PORT: the sim and the service from IMAGE on the host network, NAME-sim and
# NAME-service, with deploy/check-robot.toml on PORT; $WORK/NAME.started is when the service's
# `docker run` began.
run_pair() {
	local image=$1 name=$2 port=$3 cfg=$WORK/$2-etc
	mkdir -p "$cfg"
	sed "s/^port = 5810/port = $port/" "$REPO/deploy/check-robot.toml" >"$cfg/robot.toml"
	chmod 0755 "$cfg" && chmod 0644 "$cfg/robot.toml"
	docker rm -f "$name-sim" "$name-service" >/dev/null 2>&1
	CONTAINERS+=("$name-sim" "$name-service")
	docker run -d --name "$name-sim" --network host -v "$cfg:/etc/physics-core:ro" "$image" \
		sim --port "$port" --config /etc/physics-core/robot.toml >/dev/null || return 1
	now_s >"$WORK/$name.started"
	docker run -d --name "$name-service" --network host -v "$cfg:/etc/physics-core:ro" "$image" >/dev/null || return 1
}

docker_part() {
	log "== docker: the image"
	ensure_packages docker.io || { skip "docker: no docker.io package to install"; return; }
	start_docker || { skip "docker: dockerd does not start on this machine (see above)"; return; }
	make_base_image || { fail "docker: could not make the $BASE_TAG stand-in"; return; }
	local py t0 port started_s healthy_s probe size_mb status code

	# Before the fix: the Dockerfile of $BEFORE_FIX (no libgomp1) builds, but the mass tree and
	# planning do not load in it.
	if git -C "$REPO" cat-file -e "$BEFORE_FIX:Dockerfile" 2>/dev/null; then
		git -C "$REPO" show "$BEFORE_FIX:Dockerfile" >"$WORK/Dockerfile.before"
		log "building the image from before the fix ($BEFORE_FIX's Dockerfile)"
		if docker_build --network host -f "$WORK/Dockerfile.before" -t "$IMAGE_BEFORE" "$REPO" >"$WORK/build-before.log" 2>&1; then
			docker run --rm --entrypoint python -v "$REPO/deploy:/deploy:ro" "$IMAGE_BEFORE" \
				/deploy/check_shared_libraries.py >"$WORK/ldd-before.log" 2>&1
			code=$?
			if [ $code -ne 0 ] && grep -q 'libgomp.so.1: not found' "$WORK/ldd-before.log"; then
				pass "before the fix: the ldd check fails in the old image: $(grep -o 'libgomp.so.1: not found, needed by [^;]*' "$WORK/ldd-before.log" | head -1)"
			else
				fail "before the fix: the ldd check did not find libgomp.so.1 missing in the old image (exit $code)"
			fi
			port=$(free_port)
			run_pair "$IMAGE_BEFORE" pc-before "$port" || fail "before the fix: containers did not start"
			py=$(host_python) || { fail "docker: host venv"; return; }
			"$py" "$REPO/deploy/nt_probe.py" "$port" --timeout-s 20 --settle-s 3 >"$WORK/probe-before.json"
			docker logs pc-before-service >"$WORK/before-service.log" 2>&1
			# The daemon must say so: an error naming the part and libgomp, and Health/Status
			# degraded with the mass tree and planning named, and no centre of mass or constraints.
			if grep '"level": "error"' "$WORK/before-service.log" | grep -q 'libgomp.so.1' \
				&& python3 -c '
import json, sys
r = json.load(open(sys.argv[1]))
named = " ".join(r["degraded_inputs"] or [])
sys.exit(0 if (r["status"] or "").startswith("degraded") and "mass tree" in named and "planning" in named
         and {"Mass/CenterOfMass", "Constraints/SpeedScale"} <= set(r["missing"]) else 1)' "$WORK/probe-before.json"; then
				pass "before the fix: the old image's service logs the missing part as an error: $(grep '"level": "error"' "$WORK/before-service.log" | grep -o '"part": "[^"]*"[^}]*libgomp[^"]*"' | head -1)"
				result "      before the fix over NT: $(cat "$WORK/probe-before.json")"
			else
				fail "before the fix: expected an error naming libgomp.so.1 and Health/Status degraded naming the mass tree and planning; probe: $(cat "$WORK/probe-before.json"); log: $(grep -v summary "$WORK/before-service.log" | head -n 5)"
			fi
			docker run --rm -v "$WORK/pc-before-etc:/etc/physics-core:ro" "$IMAGE_BEFORE" \
				check-config /etc/physics-core/robot.toml >"$WORK/check-config-before.log" 2>&1
			code=$?
			if [ $code = 1 ] && grep -q 'libgomp1' "$WORK/check-config-before.log"; then
				pass "before the fix: check-config exits 1 in the old image: $(grep -m1 'libgomp' "$WORK/check-config-before.log")"
			else
				fail "before the fix: check-config exit $code: $(tail -n 3 "$WORK/check-config-before.log")"
			fi
			docker rm -f pc-before-sim pc-before-service >/dev/null 2>&1
		else
			fail "before the fix: the old image did not build: $(tail -n 3 "$WORK/build-before.log")"
		fi
		# The fixed Dockerfile without libgomp1: its ldd step must fail the build.
		sed 's/^RUN packages="libgomp1 libatomic1"/RUN packages="libatomic1"/' "$REPO/Dockerfile" >"$WORK/Dockerfile.without-runtime"
		if cmp -s "$REPO/Dockerfile" "$WORK/Dockerfile.without-runtime"; then
			fail "could not remove libgomp1 from a copy of the Dockerfile (its 'RUN packages=' line changed?)"
		elif docker_build --network host -f "$WORK/Dockerfile.without-runtime" -t physics-core-image:without-runtime "$REPO" >"$WORK/build-without.log" 2>&1; then
			fail "the Dockerfile without libgomp1 built: its ldd step did not fail the build"
		elif grep -q 'libgomp.so.1: not found' "$WORK/build-without.log"; then
			pass "the Dockerfile without libgomp1 fails at its ldd step: $(grep -o 'libgomp.so.1: not found, needed by [^;]*' "$WORK/build-without.log" | head -1)"
		else
			fail "the Dockerfile without libgomp1 failed, but not at the ldd step: $(tail -n 3 "$WORK/build-without.log")"
		fi
	else
		skip "docker: before the fix: commit $BEFORE_FIX is not in this clone's history"
	fi

	# The image.
	log "building $IMAGE"
	t0=$(now_s)
	if ! docker_build --network host -t "$IMAGE" "$REPO" >"$WORK/build.log" 2>&1; then
		fail "docker build: $(tail -n 5 "$WORK/build.log")"
		return
	fi
	size_mb=$(( $(docker image inspect -f '{{.Size}}' "$IMAGE") / 1000000 ))
	pass "docker build in $(since_s "$t0") s; image $size_mb MB; $(grep -o 'shared libraries: all found for [0-9]* shared objects' "$WORK/build.log" | head -1 | grep . || echo 'the ldd step cached from an earlier build of the same files')"

	port=$(free_port)
	py=$(host_python) || { fail "docker: host venv"; return; }
	run_pair "$IMAGE" pc-check "$port" || { fail "docker run of $IMAGE failed"; return; }
	started_s=$(cat "$WORK/pc-check.started")
	if "$py" "$REPO/deploy/nt_probe.py" "$port" --timeout-s 60 --settle-s 3 --since-epoch-s "$started_s" >"$WORK/probe.json"; then
		pass "over NT: healthy, Mass/CenterOfMass, Constraints/SpeedScale and Launch/* published: $(cat "$WORK/probe.json")"
	else
		fail "over NT: $(cat "$WORK/probe.json")"
	fi
	healthy_s=""
	for _ in $(seq 1 120); do
		status=$(docker inspect -f '{{.State.Health.Status}}' pc-check-service 2>/dev/null)
		[ "$status" = healthy ] && { healthy_s=$(since_s "$started_s"); break; }
		[ "$status" = unhealthy ] && break
		sleep 0.25
	done
	if [ -n "$healthy_s" ]; then
		pass "HEALTHCHECK: healthy $healthy_s s after docker run (the first check runs after --interval=10s; the checks' exit codes and durations: $(docker inspect -f '{{range .State.Health.Log}}{{.ExitCode}} in {{.End.Sub .Start}}, {{end}}' pc-check-service)); $(docker inspect -f '{{(index .State.Health.Log 0).Output}}' pc-check-service | tr -d '\n')"
	else
		fail "HEALTHCHECK: $status after $(since_s "$started_s") s"
	fi
	docker logs pc-check-service >"$WORK/service.log" 2>&1
	grep -q '"extensions": \["mass_tree", "identification", "planning"\]' "$WORK/service.log" \
		&& pass "the service loaded mass_tree, identification and planning" \
		|| fail "the service's extensions: $(grep -o '"extensions": [^]]*]' "$WORK/service.log" | head -1)"
	grep -q 'libgomp' "$WORK/service.log" && fail "the fixed image's log names libgomp: $(grep libgomp "$WORK/service.log" | head -1)"
	if docker run --rm -v "$WORK/pc-check-etc:/etc/physics-core:ro" "$IMAGE" \
		check-config /etc/physics-core/robot.toml >"$WORK/check-config.log" 2>&1; then
		pass "check-config in the image exits 0: $(tail -n 2 "$WORK/check-config.log" | tr '\n' ' ')"
	else
		fail "check-config in the image: $(tail -n 3 "$WORK/check-config.log" | tr '\n' ' ')"
	fi
	t0=$(now_s)
	docker stop -t 15 pc-check-service >/dev/null
	code=$(docker inspect -f '{{.State.ExitCode}}' pc-check-service)
	[ "$code" = 0 ] && pass "docker stop: exit 0 in $(since_s "$t0") s" || fail "docker stop: exit $code"
	docker rm -f pc-check-service >/dev/null 2>&1

	# docs/docker.md's locked-down run: read-only root, no capabilities, no new privileges.
	docker run -d --name pc-check-service --network host --read-only --cap-drop=ALL \
		--security-opt no-new-privileges --tmpfs /run/physics-core:uid=10001,gid=10001 \
		-v "$WORK/pc-check-etc:/etc/physics-core:ro" "$IMAGE" >/dev/null
	if "$py" "$REPO/deploy/nt_probe.py" "$port" --timeout-s 60 --settle-s 2 >"$WORK/probe-tight.json"; then
		pass "read-only, --cap-drop=ALL, no-new-privileges: healthy and every topic published"
	else
		fail "read-only, --cap-drop=ALL, no-new-privileges: $(cat "$WORK/probe-tight.json"); $(docker logs pc-check-service 2>&1 | tail -n 3)"
	fi
	docker stop -t 15 pc-check-service >/dev/null
	code=$(docker inspect -f '{{.State.ExitCode}}' pc-check-service)
	[ "$code" = 0 ] || fail "docker stop of the read-only container: exit $code"
	docker rm -f pc-check-sim pc-check-service >/dev/null 2>&1
}

# --- part 2: the unit under a real systemd ------------------------------------------------------

# in_box CMD...: run CMD in the systemd container.
in_box() { docker exec pc-systemd "$@"; }
unit_prop() { in_box systemctl show -p "$1" --value physics-core; }
# Sets $text to the unit's status text once it reads healthy, or to the last text after 15 s.
wait_healthy_status() {
	text=""
	for _ in $(seq 1 60); do
		text=$(unit_prop StatusText)
		case $text in healthy*) return ;; esac
		sleep 0.25
	done
}

# The unit's hardening lines (each `Key=value` of [Service] that is not about running it), as
# `systemd-run -p` arguments, so the probe can run under exactly those settings.
hardening_properties() {
	sed -n '/^\[Service\]/,/^\[/p' "$REPO/systemd/physics-core.service" \
		| grep -E '^(NoNewPrivileges|Protect[A-Za-z]*|Private[A-Za-z]*|Restrict[A-Za-z]*|LockPersonality|SystemCallArchitectures|CapabilityBoundingSet|AmbientCapabilities|UMask|ReadWritePaths)=' \
		| sed 's/^/-p\n/'
}

systemd_part() {
	log "== systemd: the unit under systemd as PID 1 in a container"
	ensure_packages docker.io || { skip "systemd: no docker.io package to install"; return; }
	start_docker || { skip "systemd: dockerd does not start on this machine"; return; }
	make_base_image || { fail "systemd: could not make the $BASE_TAG stand-in"; return; }
	local t0 pid pid2 status text restart_s probe_hard probe_plain name want line
	log "building the coprocessor stand-in (deploy/coprocessor.Dockerfile)"
	if ! docker_build --network host -f "$REPO/deploy/coprocessor.Dockerfile" -t physics-core-coprocessor:check "$REPO" \
		>"$WORK/build-coprocessor.log" 2>&1; then
		fail "systemd: the coprocessor image did not build: $(tail -n 5 "$WORK/build-coprocessor.log")"
		return
	fi
	docker rm -f pc-systemd >/dev/null 2>&1
	CONTAINERS+=(pc-systemd)
	# Its own network namespace (loopback only): the sim and the daemon meet on 127.0.0.1:5810,
	# as in the guide's config.
	if ! docker run -d --name pc-systemd --cap-add SYS_ADMIN --tmpfs /run --tmpfs /run/lock \
		-v /sys/fs/cgroup:/sys/fs/cgroup:ro physics-core-coprocessor:check >/dev/null; then
		skip "systemd: a container with systemd as PID 1 cannot be started here"
		return
	fi
	for _ in $(seq 1 60); do
		status=$(in_box systemctl is-system-running 2>/dev/null)
		case $status in running | degraded) break ;; esac
		sleep 0.5
	done
	case $status in
	running | degraded) ;;
	*)
		skip "systemd: systemd as PID 1 did not come up in the container ($status): $(docker logs pc-systemd 2>&1 | tail -n 3 | tr '\n' ' ')"
		return
		;;
	esac
	result "      systemd $(in_box systemctl --version | head -1 | cut -d' ' -f2) is PID 1 in the container (system: $status)"

	in_box sh -c 'exec /opt/physics-core/venv/bin/physics-core sim --port 5810 --config /etc/physics-core/robot.toml >/var/log/physics-core-sim.log 2>&1' &
	t0=$(now_s)
	in_box systemctl start physics-core || { fail "systemctl start: $(in_box journalctl -u physics-core -n 5 -o cat)"; return; }
	pass "systemctl start: active in $(since_s "$t0") s (Type=notify: READY=1 received)"
	wait_healthy_status
	case $text in
	healthy*) pass "systemctl status shows the health: \"$text\" ($(since_s "$t0") s after start)" ;;
	*) fail "status text: \"$text\"" ;;
	esac

	# The unit records by default (--record /var/lib/physics-core/recordings), under its hardening.
	line=$(in_box sh -c 'ls -l /var/lib/physics-core/recordings/FRC_*.wpilog 2>/dev/null | tail -n 1')
	if [ -n "$line" ]; then
		pass "recording under the unit: $(echo "$line" | awk '{print $NF ", " $5 " bytes, owner " $3}')"
	else
		fail "recording under the unit: no FRC_*.wpilog in /var/lib/physics-core/recordings ($(in_box journalctl -u physics-core -o cat --no-pager | grep -i record | tail -n 2 | tr '\n' ' '))"
	fi

	# Hardening, on the daemon itself (/proc/MAINPID from outside its namespace), ...
	pid=$(unit_prop MainPID)
	in_box cat "/proc/$pid/status" >"$WORK/main-status"
	in_box cat "/proc/$pid/mountinfo" >"$WORK/main-mountinfo"
	in_box cat /proc/1/mountinfo >"$WORK/pid1-mountinfo"
	mount_opts() { awk -v m="$2" '$5 == m { o = $6 " " $0 } END { print o }' "$1"; }
	check_hard() { if eval "$2"; then pass "hardening: $1"; else fail "hardening: $1 NOT in force"; fi; }
	# check_ro SETTING PATH: PATH read-only for the daemon; where it is read-only for PID 1 too
	# (Docker mounts /proc/sys and the cgroup tree read-only) this container cannot show the setting.
	check_ro() {
		local main pid1
		main=$(mount_opts "$WORK/main-mountinfo" "$2" | cut -d' ' -f1)
		pid1=$(mount_opts "$WORK/pid1-mountinfo" "$2" | cut -d' ' -f1)
		if ! [[ $main =~ ^ro(,|$) ]]; then
			fail "hardening: $1 NOT in force ($2 is ${main:-not a mount} for the daemon)"
		elif [[ $pid1 =~ ^ro(,|$) ]]; then
			result "      (cannot be shown here) hardening: $1: $2 is read-only for the daemon, but already for every process in this container"
		else
			pass "hardening: $1 ($2 read-only for the daemon, read-write outside its namespace)"
		fi
	}
	check_hard "User=physics-core (uid $(awk '/^Uid:/ {print $2}' "$WORK/main-status"))" \
		"[ \"\$(awk '/^Uid:/ {print \$2}' \"$WORK/main-status\")\" = \"\$(in_box id -u physics-core)\" ]"
	check_hard "NoNewPrivileges=yes (NoNewPrivs: 1)" "grep -q '^NoNewPrivs:[[:space:]]*1' \"$WORK/main-status\""
	check_hard "CapabilityBoundingSet= (CapBnd and CapEff 0)" "grep -q '^CapBnd:[[:space:]]*0*$' \"$WORK/main-status\" && grep -q '^CapEff:[[:space:]]*0*$' \"$WORK/main-status\""
	check_hard "seccomp filters (SystemCallArchitectures, Restrict*, Protect{Clock,KernelModules,KernelLogs}, LockPersonality): Seccomp 2, $(awk '/^Seccomp_filters:/ {print $2}' "$WORK/main-status") filters" \
		"grep -q '^Seccomp:[[:space:]]*2' \"$WORK/main-status\""
	check_ro "ProtectSystem=strict" /
	check_hard "ReadWritePaths (/var/lib/physics-core writable)" "mount_opts \"$WORK/main-mountinfo\" /var/lib/physics-core | grep -qE '^rw[, ]'"
	check_hard "PrivateTmp=yes (/tmp a mount of its own)" "[ -n \"\$(mount_opts \"$WORK/main-mountinfo\" /tmp)\" ] && [ \"\$(mount_opts \"$WORK/main-mountinfo\" /tmp)\" != \"\$(mount_opts \"$WORK/pid1-mountinfo\" /tmp)\" ]"
	check_ro "ProtectKernelTunables=yes" /proc/sys
	check_ro "ProtectControlGroups=yes" /sys/fs/cgroup
	check_hard "ProtectProc=invisible (/proc with hidepid=invisible)" "grep -E ' /proc .*(hidepid=invisible|hidepid=2)' \"$WORK/main-mountinfo\" >/dev/null"
	check_hard "ProtectHostname=yes (a UTS namespace of its own)" "[ \"\$(in_box readlink /proc/$pid/ns/uts)\" != \"\$(in_box readlink /proc/1/ns/uts)\" ]"
	check_hard "ProtectHome=yes (/home inaccessible)" "[ -n \"\$(mount_opts \"$WORK/main-mountinfo\" /home)\" ]"

	# ... and by trying, as the service's user, what each line forbids: under the unit's own
	# hardening lines (a transient unit) and without them (the control).
	in_box sh -c 'install -d -o physics-core /srv/physics-core-probe && touch /tmp/physics-core-probe-marker && mknod -m 666 /dev/physics-core-probe c 1 3 2>/dev/null; true'
	mapfile -t props < <(hardening_properties)
	in_box install -m 0644 /root/physics-core/deploy/hardening_probe.py /usr/local/lib/physics-core-hardening-probe.py
	local probe_args=(/opt/physics-core/venv/bin/python /usr/local/lib/physics-core-hardening-probe.py /var/lib/physics-core /srv/physics-core-probe /tmp/physics-core-probe-marker /dev/physics-core-probe)
	probe_hard=$(in_box systemd-run --quiet --wait --pipe -p User=physics-core -p StateDirectory=physics-core "${props[@]}" "${probe_args[@]}" 2>"$WORK/probe-hard.err")
	probe_plain=$(in_box systemd-run --quiet --wait --pipe -p User=physics-core -p StateDirectory=physics-core "${probe_args[@]}" 2>"$WORK/probe-plain.err")
	if [ -z "$probe_hard" ] || [ -z "$probe_plain" ]; then
		fail "hardening probe did not run: $(cat "$WORK/probe-hard.err" "$WORK/probe-plain.err" | tail -n 3)"
	else
		python3 - "$probe_plain" "$probe_hard" >"$WORK/probe.txt" <<'PY'
import json, sys
plain, hard = json.loads(sys.argv[1]), json.loads(sys.argv[2])
setting = {
    "write outside ReadWritePaths": "ProtectSystem=strict", "write in ReadWritePaths": "ReadWritePaths (must stay allowed)",
    "list /home": "ProtectHome=yes", "see the host's /tmp": "PrivateTmp=yes", "see a host device node": "PrivateDevices=yes",
    "see PID 1 in /proc": "ProtectProc=invisible", "unshare a user namespace": "RestrictNamespaces=yes",
    "open an AF_NETLINK socket": "RestrictAddressFamilies=AF_INET AF_INET6 AF_UNIX", "change personality": "LockPersonality=yes",
    "set the setuid bit": "RestrictSUIDSGID=yes", "new file readable by others": "UMask=0027",
    "gain privileges (NoNewPrivs 0)": "NoNewPrivileges=yes", "capability bounding set non-empty": "CapabilityBoundingSet=",
}
seccomp = "SystemCallArchitectures=native, SystemCallFilter-based Protect*/Restrict*/LockPersonality"
bad = 0
for probe, name in setting.items():
    p, h = plain.get(probe, "?"), hard.get(probe, "?")
    if probe == "write in ReadWritePaths":
        verdict = "PASS " if h == "allowed" else "FAIL "
    elif p == "allowed" and h.startswith("refused"):
        verdict = "PASS "
    elif p.startswith("refused") and h.startswith("refused"):
        verdict = "N/A  "  # refused without the setting too: this container cannot show it
    else:
        verdict = "FAIL "
    bad += verdict == "FAIL "
    print(f"{verdict} hardening probe: {name}: without it {p}, with it {h}")
p, h = plain.get("seccomp filters", "?"), hard.get("seccomp filters", "?")
ok = p.isdigit() and h.isdigit() and int(h) > int(p)
bad += not ok
print(f"{'PASS ' if ok else 'FAIL '} hardening probe: {seccomp}: seccomp filters without them {p}, with them {h}")
sys.exit(1 if bad else 0)
PY
		[ $? = 0 ] || FAILED=1
		sed 's/^N\/A   /      (cannot be shown here) /' "$WORK/probe.txt" | tee -a "$SUMMARY"
	fi
	result "      systemd-analyze security: $(in_box systemd-analyze security physics-core 2>/dev/null | tail -n 1)"

	# The watchdog: a stopped main process sends no WATCHDOG=1; WatchdogSec=5 later systemd kills it
	# (SIGABRT, then SIGCONT so the stopped process receives it) and Restart=always starts a new one.
	pid=$(unit_prop MainPID)
	local restarts0
	restarts0=$(unit_prop NRestarts)
	t0=$(now_s)
	in_box sh -c "kill -STOP $pid"
	restart_s=""
	for _ in $(seq 1 120); do
		pid2=$(unit_prop MainPID)
		if [ "$pid2" != 0 ] && [ "$pid2" != "$pid" ] && [ "$(in_box systemctl is-active physics-core)" = active ]; then
			restart_s=$(since_s "$t0")
			break
		fi
		sleep 0.25
	done
	if [ -n "$restart_s" ] && in_box journalctl -u physics-core -o cat --no-pager | grep -qi 'watchdog timeout'; then
		pass "watchdog: kill -STOP $pid -> 'Watchdog timeout', killed and restarted as PID $pid2, active again $restart_s s later (NRestarts $restarts0 -> $(unit_prop NRestarts))"
	else
		fail "watchdog: no restart within 30 s of kill -STOP $pid ($(in_box journalctl -u physics-core -o cat --no-pager | tail -n 3 | tr '\n' ' '))"
	fi
	wait_healthy_status
	case $text in healthy*) pass "after the restart: \"$text\"" ;; *) fail "after the restart the status text is \"$text\"" ;; esac

	t0=$(now_s)
	in_box systemctl stop physics-core
	line="Result=$(unit_prop Result) ExecMainStatus=$(unit_prop ExecMainStatus) ExecMainCode=$(unit_prop ExecMainCode)"
	if [[ $line == "Result=success ExecMainStatus=0 ExecMainCode=1" ]]; then
		pass "systemctl stop: clean in $(since_s "$t0") s ($line, 1 = exited)"
	else
		fail "systemctl stop: $line"
	fi
	in_box journalctl -u physics-core -o cat --no-pager >"$WORK/journal.log" 2>&1
	docker stop -t 10 pc-systemd >/dev/null 2>&1
	docker rm -f pc-systemd >/dev/null 2>&1
}

# --- part 3: arm64 under emulation --------------------------------------------------------------

# in_root ROOT CMD...: run CMD in the arm64 root with /proc, /sys and /dev from the host.
in_root() {
	local root=$1
	shift
	chroot "$root" /usr/bin/env -i HOME=/root LANG=C.UTF-8 PATH=/usr/local/bin:/usr/bin:/bin:/usr/sbin:/sbin "$@"
}

mount_into() {
	local root=$1 d
	for d in proc sys dev dev/pts; do
		mountpoint -q "$root/$d" && continue
		case $d in
		proc) mount -t proc proc "$root/proc" ;;
		*) mount --rbind "/$d" "$root/$d" && mount --make-rslave "$root/$d" ;;
		esac && MOUNTED+=("$root/$d")
	done
}

arm64_part() {
	log "== arm64: Debian 12 arm64 under qemu-user"
	ensure_packages qemu-user-static binfmt-support debootstrap \
		|| { skip "arm64: qemu-user-static, binfmt-support or debootstrap cannot be installed"; return; }
	if [ ! -e /proc/sys/fs/binfmt_misc/register ]; then
		mount -t binfmt_misc binfmt_misc /proc/sys/fs/binfmt_misc 2>/dev/null \
			|| { skip "arm64: binfmt_misc cannot be mounted here (no emulation of foreign binaries)"; return; }
	fi
	update-binfmts --enable qemu-aarch64 >/dev/null 2>&1
	grep -q '^enabled' /proc/sys/fs/binfmt_misc/qemu-aarch64 2>/dev/null \
		|| { skip "arm64: the qemu-aarch64 binfmt handler is not registered"; return; }
	# The test root starts as a copy of the arm64 stand-in's root (one debootstrap for both).
	make_root arm64 base-arm64-bookworm || { fail "arm64: debootstrap --arch=arm64 failed"; return; }
	[ -d "$CACHE/arm64-bookworm" ] || cp -a "$CACHE/base-arm64-bookworm" "$CACHE/arm64-bookworm"
	local root=$CACHE/arm64-bookworm venv=/opt/physics-core/venv t0 py x86 code
	mount_into "$root"
	cp /etc/resolv.conf "$root/etc/resolv.conf"
	cp /etc/ssl/certs/ca-certificates.crt "$root/etc/ssl/certs/ca-certificates.crt"
	result "      arm64 root: $(in_root "$root" uname -m), $(in_root "$root" ldd --version | head -1), $(in_root "$root" python3 --version)"

	# The system packages docs/install-coprocessor.md names (libatomic1 for ntcore, libgomp1 for
	# Pinocchio), then the package as the guide installs it.
	t0=$(now_s)
	in_root "$root" sh -c 'dpkg-query -W libatomic1 libgomp1 >/dev/null 2>&1 || { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq libatomic1 libgomp1; }' \
		>"$WORK/arm64-apt.log" 2>&1 || { fail "arm64: apt-get install libatomic1 libgomp1: $(tail -n 3 "$WORK/arm64-apt.log")"; return; }
	rm -rf "$root/src/physics-core" && mkdir -p "$root/src/physics-core"
	git -C "$REPO" ls-files -co --exclude-standard -z | (cd "$REPO" && xargs -0 tar -c --ignore-failed-read 2>/dev/null) \
		| tar -C "$root/src/physics-core" -x
	[ -x "$root$venv/bin/python" ] || in_root "$root" python3 -m venv "$venv"
	log "arm64: pip install (emulated; minutes on a cold cache)"
	if ! in_root "$root" "$venv/bin/pip" install -q --disable-pip-version-check /src/physics-core pytest hypothesis \
		>"$WORK/arm64-pip.log" 2>&1; then
		fail "arm64: pip install: $(tail -n 5 "$WORK/arm64-pip.log")"
		return
	fi
	pass "arm64: pip install of the package (wheels only) in $(since_s "$t0") s: $(in_root "$root" "$venv/bin/pip" list 2>/dev/null | grep -E '^(pyntcore|pin|numpy|robotpy-wpimath) ' | tr -s ' ' | tr '\n' ',' | sed 's/,$//')"
	in_root "$root" "$venv/bin/python" /src/physics-core/deploy/check_shared_libraries.py >"$WORK/arm64-ldd.log" 2>&1 \
		&& pass "arm64: $(cat "$WORK/arm64-ldd.log")" || fail "arm64: $(cat "$WORK/arm64-ldd.log")"

	t0=$(now_s)
	if in_root "$root" "$venv/bin/physics-core" demo >"$WORK/arm64-demo.log" 2>&1; then
		pass "arm64: physics-core demo exits 0 in $(since_s "$t0") s: $(grep -v '^{' "$WORK/arm64-demo.log" | tail -n 2 | tr '\n' ' ' | cut -c1-300)"
	else
		fail "arm64: physics-core demo: $(tail -n 5 "$WORK/arm64-demo.log")"
	fi

	t0=$(now_s)
	in_root "$root" "$venv/bin/physics-core" validate --json >"$WORK/validate-arm64.json" 2>"$WORK/validate-arm64.err"
	code=$?
	log "arm64: validate in $(since_s "$t0") s (exit $code)"
	if py=$(host_python); then
		"${py%/python}/physics-core" validate --json >"$WORK/validate-x86.json" 2>/dev/null
		if "$py" "$REPO/deploy/compare_validate.py" "$WORK/validate-x86.json" "$WORK/validate-arm64.json" >"$WORK/compare.log" 2>&1; then
			pass "arm64: validate --json (exit $code) equals x86 scenario for scenario: $(tail -n 1 "$WORK/compare.log")"
		else
			fail "arm64: validate --json differs from x86: $(cat "$WORK/compare.log")"
		fi
	else
		fail "arm64: no host venv for the x86 validate"
	fi

	if command -v docker >/dev/null && start_docker >/dev/null && [ -s "$WORK/validate-x86.json" ]; then
		arm64_image "$py"
	else
		skip "arm64 image: no Docker engine (or no x86 validate) to build the image for linux/arm64"
	fi

	t0=$(now_s)
	if in_root "$root" sh -c "cd /src/physics-core && $venv/bin/python -m pytest -p no:cacheprovider tests/core tests/models" \
		>"$WORK/arm64-pytest.log" 2>&1; then
		pass "arm64: pytest tests/core tests/models: $(grep -E '[0-9]+ passed' "$WORK/arm64-pytest.log" | tail -n 1) (wall $(since_s "$t0") s)"
	else
		fail "arm64: pytest tests/core tests/models: $(tail -n 15 "$WORK/arm64-pytest.log")"
	fi
}

# --- main ---------------------------------------------------------------------------------------

main() {
	local part t0 total0
	if [ "$(id -u)" != 0 ]; then
		skip "deploy check: needs root (debootstrap, dockerd, chroot, binfmt_misc); run it with sudo"
		exit 0
	fi
	if ! command -v apt-get >/dev/null || ! command -v dpkg-query >/dev/null; then
		skip "deploy check: needs a Debian or Ubuntu host (apt-get) for docker.io, debootstrap and qemu-user-static"
		exit 0
	fi
	mkdir -p "$CACHE"
	total0=$(now_s)
	for part in "${PARTS[@]}"; do
		case $part in
		docker | systemd | arm64) ;;
		*) echo "deploy/check.sh: unknown part '$part'; expected docker, systemd or arm64" >&2; exit 2 ;;
		esac
		t0=$(now_s)
		"${part}_part"
		result "      ($part: $(since_s "$t0") s)"
	done
	echo
	echo "== deploy/check.sh summary ($(since_s "$total0") s, cache $CACHE)"
	cat "$SUMMARY"
	[ $FAILED = 0 ] && echo "deploy check: passed" || echo "deploy check: FAILED"
	exit $FAILED
}

main
