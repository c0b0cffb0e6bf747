#!/usr/bin/env bash
# Makes sure this machine can run restir: a Rust toolchain and a Vulkan driver.
# Where no Vulkan driver (ICD) is installed, installs Mesa's software one (lavapipe) with apt,
# from a Mesa of at least 24.1 where the distribution offers one (Debian 12: its official
# backports suite; Ubuntu 24.04 and Debian 13: their own archive). Mesa 24.1+ runs restir's
# shaders 2.6-3.9x faster than Debian 12's Mesa 22.3 and has ray queries.
# With --upgrade, also replaces an installed lavapipe older than 24.1 by a current one.
# Safe to run again: it does nothing when everything is present.
set -euo pipefail

UPGRADE=0
for arg in "$@"; do
    case "$arg" in
        --upgrade) UPGRADE=1 ;;
        *) echo "usage: $0 [--upgrade]" >&2; exit 2 ;;
    esac
done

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
# The installed mesa-vulkan-drivers version (empty when not installed through dpkg).
mesa_version() {
    dpkg-query -W -f='${Version}' mesa-vulkan-drivers 2>/dev/null || true
}
# Whether Debian version $1 is at least 24.1.
mesa_current() {
    dpkg --compare-versions "$1" ge 24.1
}

SUDO=""
if [ "$(id -u)" != 0 ]; then
    SUDO="sudo"
fi
export DEBIAN_FRONTEND=noninteractive

# Installs lavapipe and the loader: from bookworm-backports on Debian 12, else the archive.
install_lavapipe() {
    if ! command -v apt-get >/dev/null 2>&1; then
        echo "This is not a Debian/Ubuntu system: install a Vulkan driver (Mesa's lavapipe or your GPU's) and the Vulkan loader by hand." >&2
        exit 1
    fi
    local codename="" target=()
    if [ -r /etc/os-release ]; then
        codename="$(. /etc/os-release && echo "${VERSION_CODENAME:-}")"
    fi
    if [ "$codename" = bookworm ]; then
        local list=/etc/apt/sources.list.d/restir-bookworm-backports.sources
        if ! grep -rqs 'bookworm-backports' /etc/apt/sources.list /etc/apt/sources.list.d/; then
            echo "Adding Debian's official bookworm-backports suite (for Mesa 25's lavapipe) as $list" >&2
            printf 'Types: deb\nURIs: http://deb.debian.org/debian\nSuites: bookworm-backports\nComponents: main\nSigned-By: /usr/share/keyrings/debian-archive-keyring.gpg\n' \
                | $SUDO tee "$list" >/dev/null
        fi
        target=(-t bookworm-backports)
    fi
    $SUDO apt-get update -qq
    $SUDO apt-get install -y -qq --no-install-recommends "${target[@]}" mesa-vulkan-drivers libvulkan1 >/dev/null
}

if [ -z "$(icds)" ] || ! loader_present; then
    echo "No Vulkan driver found: installing Mesa's software Vulkan (lavapipe)..." >&2
    install_lavapipe
elif [ -n "$(mesa_version)" ] && ! mesa_current "$(mesa_version)"; then
    if [ "$UPGRADE" = 1 ]; then
        echo "Mesa $(mesa_version) is older than 24.1: installing a current lavapipe..." >&2
        install_lavapipe
    else
        echo "note: Mesa $(mesa_version)'s lavapipe is older than 24.1: restir runs 2.6-3.9x slower on it and without ray queries ($0 --upgrade installs a current one)" >&2
    fi
fi
if [ -z "$(icds)" ]; then
    echo "Installing the Vulkan driver did not produce an ICD file under /usr/share/vulkan/icd.d." >&2
    exit 1
fi
if [ -n "$(mesa_version)" ] && ! mesa_current "$(mesa_version)"; then
    echo "note: Mesa $(mesa_version) is what this distribution offers: restir works, more slowly than on Mesa 24.1+" >&2
fi
