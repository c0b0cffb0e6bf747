#!/usr/bin/env bash
# Makes sure this machine can run restir: a Rust toolchain and a Vulkan driver.
# Where no Vulkan driver (ICD) is installed, installs Mesa's software one (lavapipe) with apt.
# Safe to run again: it does nothing when everything is present.
set -euo pipefail

if ! command -v cargo >/dev/null 2>&1; then
    echo "restir needs a Rust toolchain (1.87 or newer): install it with rustup (https://rustup.rs)," >&2
    echo "e.g. curl --proto '=https' --tlsv1.2 -sSf https://sh.rustup.rs | sh -s -- -y" >&2
    exit 1
fi

icds() {
    ls /usr/share/vulkan/icd.d/*.json /etc/vulkan/icd.d/*.json /usr/local/share/vulkan/icd.d/*.json 2>/dev/null || true
}
loader_present() {
    ldconfig -p 2>/dev/null | grep -q 'libvulkan\.so\.1'
}

if [ -z "$(icds)" ] || ! loader_present; then
    echo "No Vulkan driver found: installing Mesa's software Vulkan (lavapipe)..." >&2
    if ! command -v apt-get >/dev/null 2>&1; then
        echo "This is not a Debian/Ubuntu system: install a Vulkan driver (Mesa's lavapipe or your GPU's) and the Vulkan loader by hand." >&2
        exit 1
    fi
    SUDO=""
    if [ "$(id -u)" != 0 ]; then
        SUDO="sudo"
    fi
    export DEBIAN_FRONTEND=noninteractive
    $SUDO apt-get update -qq
    $SUDO apt-get install -y -qq --no-install-recommends mesa-vulkan-drivers libvulkan1 >/dev/null
fi
if [ -z "$(icds)" ]; then
    echo "Installing the Vulkan driver did not produce an ICD file under /usr/share/vulkan/icd.d." >&2
    exit 1
fi
