#!/usr/bin/env bash
# Installs meshoptimizer's gltfpack (Debian/Ubuntu package gltfpack, 0.18 on Debian 12), with
# which the compressed-glTF tests (KHR_mesh_quantization, EXT_meshopt_compression) pack the
# bundled scenes and sample models at test time. Safe to run again: it does nothing when
# gltfpack is present.
set -euo pipefail
if command -v gltfpack >/dev/null 2>&1; then
    exit 0
fi
SUDO=""
if [ "$(id -u)" -ne 0 ]; then
    SUDO="sudo"
fi
if ! command -v apt-get >/dev/null 2>&1; then
    echo "The compressed-glTF tests need gltfpack (meshoptimizer 0.18 or newer) on the PATH: install it with your package manager." >&2
    exit 1
fi
echo "Installing gltfpack (apt) for the compressed-glTF tests..." >&2
$SUDO apt-get update -qq
$SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq gltfpack >/dev/null
command -v gltfpack >/dev/null 2>&1 || {
    echo "apt installed no gltfpack" >&2
    exit 1
}
