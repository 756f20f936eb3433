#!/usr/bin/env bash
# Cross-builds heave-rig and the firmware/common unit tests for a rig architecture with Debian's
# cross compiler and runs them under qemu-user (ctest label `cross`, tests run with the sysroot).
#   scripts/cross-test.sh aarch64|i686 [BUILD_DIR]      (default build/cross-<arch>)
# Exit 77 (ctest: skipped) when the cross packages are missing: scripts/setup.sh --cross installs them.
# HEAVE_CROSS_JOBS sets the build parallelism (default: all cores; ctest runs this test RUN_SERIAL).
set -euo pipefail
arch=${1:-}
case "$arch" in
  aarch64) triplet=aarch64-linux-gnu; deb_arch=arm64; qemu=qemu-aarch64; elf_machine=AArch64 ;;
  i686)    triplet=i686-linux-gnu;    deb_arch=i386;  qemu=qemu-i386;    elf_machine="Intel 80386" ;;
  *) echo "cross-test: unknown architecture '${arch}': expected aarch64 or i686" >&2; exit 2 ;;
esac
src=$(cd "$(dirname "$0")/.." && pwd)
build=${2:-$src/build/cross-$arch}

missing=()
command -v "$triplet-g++" >/dev/null || missing+=("g++-$triplet")
command -v "$qemu" >/dev/null || missing+=(qemu-user)
ls /opt/heave-cross/$deb_arch/usr/lib/*/liblcm.so.1 >/dev/null 2>&1 || missing+=("liblcm1:$deb_arch (unpacked in /opt/heave-cross)")
for p in libgtest-dev libtomlplusplus-dev libsodium-dev libglib2.0-0; do
  dpkg-query -W -f='${Status}' "$p:$deb_arch" 2>/dev/null | grep -q "install ok installed" || missing+=("$p:$deb_arch")
done
if [[ ${#missing[@]} -gt 0 ]]; then
  echo "cross-test: SKIPPED for $arch: missing ${missing[*]}; run 'scripts/setup.sh --cross'"
  exit 77
fi

jobs=${HEAVE_CROSS_JOBS:-$(nproc)}
cmake -S "$src" -B "$build" -G Ninja --toolchain "$src/cmake/toolchains/$triplet.cmake" \
      -DCMAKE_BUILD_TYPE=Release -DHEAVE_WERROR=ON -DHEAVE_BUILD_HOST=OFF -DHEAVE_BUILD_BENCH=OFF \
      -DHEAVE_BUILD_TESTS=ON >"$build.configure.log" 2>&1 || { cat "$build.configure.log"; exit 1; }
start=$SECONDS
cmake --build "$build" --target heave_cross_tests -j "$jobs"
echo "cross-test: $arch build took $((SECONDS - start)) s (-j $jobs)"
# The binary must really be the target's (a toolchain slip would build a native one that passes).
rig=$build/firmware/heave-rig
machine=$(readelf -h "$rig" | sed -n 's/^ *Machine: *//p')
echo "cross-test: $rig: $machine"
[[ $machine == "$elf_machine" ]] || { echo "cross-test: heave-rig is '$machine', expected '$elf_machine'" >&2; exit 1; }
start=$SECONDS
# The tests that start a second thread cannot run under qemu-user here: with qemu 7.2 (Debian 12)
# on this host a dynamically linked guest spins at 100 % CPU inside pthread_create, before its
# clone(2), in a 4-line program too (qemu -strace shows the last call, rt_sigprocmask; a statically
# linked build of the same program runs). Seen on aarch64 and i686 alike (2026-12-17); the earlier
# suspect, qemu's atomics, is not needed to explain it. These tests run natively in the main tree;
# everything else of firmware/ and common/ runs here.
qemu_stalls='^(SpscQueue\.TwoThreadsSeeEveryItemInOrder|TripleBuffer\.ReaderGetsNewestCompleteValues'
qemu_stalls+='|ControlLoop\.LockstepWithAnsweringDevicesLosesNoSamples|ControlLoop\.LockstepTimeoutCountsLostSamplesAndFaults'
qemu_stalls+='|ControlLoop\.StopRequestEndsInASafeStateWithTheDriveDisabled|ControlLoop\.MeasuresReceiveToTickFromTheKernelsTimestamps'
qemu_stalls+='|ControlLoop\.WakesTheLinkOnceWhenTheRawQueueReachesAQuarter|ControlLoop\.ARawQueueNobodyDrainsCountsWhatTheTickDropped'
qemu_stalls+='|Wakeup\.ANotifyFromAnotherThreadEndsAWait'
qemu_stalls+='|LcmLinkThread\.SleepsBetweenStatusesYetAnswersAMessageAndStopsAtOnce)$'
echo "cross-test: not under qemu (a guest's pthread_create stalls there; run natively): $qemu_stalls"
(cd "$build" && ctest -L cross -E "$qemu_stalls" --output-on-failure --timeout 300 -j 2)
echo "cross-test: $arch tests under $qemu took $((SECONDS - start)) s"
# The rig's .deb for this architecture: hand-written Depends (Packaging.cmake) against NEEDED.
rm -rf "$build/packages"
(cd "$build" && cpack -G DEB -D CPACK_COMPONENTS_ALL=rig -B "$build/packages/r1" >"$build.cpack.log" 2>&1) ||
  { cat "$build.cpack.log"; exit 1; }
PKG_DIR=$build/packages SOURCE_DIR=$src BUILD_DIR=$build DEB_ARCH=$deb_arch "$src/test/deploy/package_contents_test.sh"
