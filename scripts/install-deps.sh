#!/bin/sh
# Installs the system packages shadelab needs on Debian or Ubuntu, if any are missing:
#   mesa-vulkan-drivers      lavapipe, Mesa's CPU Vulkan driver (renders with no GPU)
#   libvulkan1               the Vulkan loader
#   libshaderc-dev glslang-dev spirv-tools
#                            the static libraries build.rs compiles shaders with
#   vulkan-validationlayers  VK_LAYER_KHRONOS_validation, which the tests run under
# and, with --test, what only the tests need:
#   chromium                 the headless browser the gallery page is checked in
#   xvfb xauth xdotool libxkbcommon-x11-0
#                            a virtual X server for `shadelab view`'s window, key
#                            presses sent to it, and the keyboard library winit loads
# As root it runs apt-get; otherwise through sudo; without sudo it prints the command.
set -eu

PACKAGES="mesa-vulkan-drivers libvulkan1 libshaderc-dev glslang-dev spirv-tools vulkan-validationlayers"
if [ "${1:-}" = "--test" ]; then
    PACKAGES="$PACKAGES chromium xvfb xauth xdotool libxkbcommon-x11-0"
fi

if ! command -v cargo >/dev/null 2>&1; then
    echo "shadelab needs Rust (cargo): see https://rustup.rs" >&2
    exit 1
fi

if ! command -v dpkg-query >/dev/null 2>&1; then
    echo "note: not a Debian system; make sure these (or your distribution's equivalents) are installed: $PACKAGES" >&2
    exit 0
fi

missing=""
for package in $PACKAGES; do
    if ! dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "install ok installed"; then
        missing="$missing $package"
    fi
done
[ -z "$missing" ] && exit 0

if [ "$(id -u)" -eq 0 ]; then
    sudo=""
elif command -v sudo >/dev/null 2>&1; then
    sudo="sudo"
else
    echo "missing packages:$missing" >&2
    echo "install them as root with:" >&2
    echo "    apt-get update && apt-get install -y$missing" >&2
    exit 1
fi

echo "installing:$missing"
$sudo apt-get update -qq
DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends $missing
