#!/usr/bin/env bash
# Installs every build and test dependency of Heave from Debian 12's packages.
# Idempotent: packages already present are left alone. Runs as root, or through sudo.
#   scripts/setup.sh            host, firmware and simulator build + tests
#   scripts/setup.sh --cross    also the aarch64/i686 cross toolchains (firmware deploy)
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git
  liblcm-dev liblcm-bin libglib2.0-dev     # LCM (lcm.pc names glib; Debian does not pull it in)
  libeigen3-dev libnlopt-cxx-dev libceres-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libcli11-dev libtomlplusplus-dev libspdlog-dev libfmt-dev
  gnuplot-nox                               # heave plot renders PNGs with gnuplot
  iproute2 util-linux                       # unshare + ip for the namespaced LCM tests
  libsodium-dev                             # HMAC-SHA256 tags on HEAVE_POLICY/HEAVE_COMMAND (docs/hardening.md)
  clang libclang-rt-14-dev                  # libFuzzer targets under fuzz/ (scripts/fuzz.sh)
  clang-format clang-tidy                   # the tree's format (ctest format.clang_format) and scripts/tidy.sh
  python3-cmaes nlohmann-json3-dev         # CMA-ES peer (scripts/cmaes_driver.py) and heave evaluate's JSON lines (docs/benchmarks.md)
  libcpp-httplib-dev                        # heave monitor's HTTP server (docs/monitor.md)
  chromium                                  # heave monitor's page in headless Chromium (ctest -L browser)
  default-jdk-headless liblcm-java libjchart2d-java  # heave_lcmtypes.jar for lcm-spy / lcm-logplayer-gui (scripts/spy.sh)
  python3-can                               # reads heave-sim/heave-rig --candump logs in test/canopen (candump_programs_test.sh)
  python3-canmatrix                         # reads common/heave.dbc in ctest canopen.eds (test/canopen/check_eds.py)
)
if [[ "${1:-}" == "--cross" ]]; then
  packages+=(g++-aarch64-linux-gnu g++-i686-linux-gnu qemu-user)
  # Multiarch -dev packages of the firmware's own dependencies (no NLopt/Ceres on the rig), the
  # test framework for its cross-built unit tests, and the package/deploy test tools (docs/deploy.md).
  # liblcm1/liblcm-dev are not Multi-Arch: same, so they cannot sit beside the amd64 ones: the
  # foreign liblcm1 is unpacked into /opt/heave-cross/<arch> instead (after the install below).
  for arch in arm64 i386; do
    packages+=(libglib2.0-0:$arch libtomlplusplus-dev:$arch libspdlog-dev:$arch
               libfmt-dev:$arch libgtest-dev:$arch libgmock-dev:$arch libsodium-dev:$arch)
  done
  packages+=(libeigen3-dev libcli11-dev lintian debootstrap openssh-client
             systemd file)  # systemd-analyze verify on the unit; cross-test.sh names the binaries' ELF type
  packages+=(qemu-system-x86 busybox-static cpio can-utils)  # scripts/vm-test.sh: the kernel's SocketCAN in a VM (ctest -L vm)
  unpack_cross_lcm() {
    local rc=$?
    [[ $rc -eq 0 ]] || exit $rc
    local SUDO=""; [[ $(id -u) -eq 0 ]] || SUDO=sudo
    for arch in arm64 i386; do
      local root=/opt/heave-cross/$arch
      ls "$root"/usr/lib/*/liblcm.so.1 >/dev/null 2>&1 && continue
      local tmp; tmp=$(mktemp -d); chmod 755 "$tmp"  # apt downloads as _apt
      (cd "$tmp" && apt-get download -qq "liblcm1:$arch") || { echo "setup: cannot download liblcm1:$arch" >&2; exit 1; }
      $SUDO mkdir -p "$root" && $SUDO dpkg-deb -x "$tmp"/liblcm1_*.deb "$root"
      $SUDO ln -sf liblcm.so.1 "$(dirname "$(ls "$root"/usr/lib/*/liblcm.so.1)")/liblcm.so"
      rm -rf "$tmp"
      echo "setup: unpacked liblcm1:$arch into $root"
    done
  }
  trap unpack_cross_lcm EXIT
  for arch in arm64 i386; do
    dpkg --print-foreign-architectures | grep -qx "$arch" || {
      [[ $(id -u) -eq 0 ]] && dpkg --add-architecture "$arch" || sudo dpkg --add-architecture "$arch"; }
  done
fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [[ ${#missing[@]} -eq 0 ]]; then
  echo "setup: all ${#packages[@]} packages already installed"
  exit 0
fi

SUDO=""
if [[ $(id -u) -ne 0 ]]; then
  command -v sudo >/dev/null || { echo "setup: need root or sudo to install: ${missing[*]}" >&2; exit 1; }
  SUDO=sudo
fi
echo "setup: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
