"""Write a root file system as a ``docker load`` archive for a given architecture, for
deploy/check.sh's arm64 stand-in: ``docker import --platform`` is ignored by engines without
experimental features (the image comes out labelled with the host's architecture), and a build
for linux/arm64 then refuses it.

    tar -C ROOT -c . | python docker_archive.py ARCH TAG LABEL=VALUE... > image.tar
"""

from __future__ import annotations

import hashlib
import io
import json
import shutil
import sys
import tarfile
import tempfile


def main(argv: list[str]) -> int:
    arch, tag, *labels = argv
    with tempfile.TemporaryFile() as layer:
        digest = hashlib.sha256()
        while chunk := sys.stdin.buffer.read(1 << 20):
            digest.update(chunk)
            layer.write(chunk)
        layer_size = layer.tell()
        layer.seek(0)
        config = {
            "architecture": arch,
            "os": "linux",
            "config": {
                "Env": ["PATH=/usr/local/bin:/usr/local/sbin:/usr/sbin:/usr/bin:/sbin:/bin", "LANG=C.UTF-8"],
                "Cmd": ["python3"],
                "Labels": dict(label.split("=", 1) for label in labels),
            },
            "rootfs": {"type": "layers", "diff_ids": [f"sha256:{digest.hexdigest()}"]},
            "history": [{"created_by": "deploy/check.sh stand-in (debootstrap)"}],
        }
        config_bytes = json.dumps(config).encode()
        config_name = hashlib.sha256(config_bytes).hexdigest() + ".json"
        manifest = json.dumps([{"Config": config_name, "RepoTags": [tag], "Layers": ["layer.tar"]}]).encode()
        with tarfile.open(fileobj=sys.stdout.buffer, mode="w|") as out:
            for name, data in ((config_name, config_bytes), ("manifest.json", manifest)):
                info = tarfile.TarInfo(name)
                info.size = len(data)
                out.addfile(info, io.BytesIO(data))
            info = tarfile.TarInfo("layer.tar")
            info.size = layer_size
            out.addfile(info, layer)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
