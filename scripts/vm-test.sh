#!/usr/bin/env bash
# Runs heave-rig and heave-sim over the kernel's own SocketCAN stack (vcan0) inside a qemu virtual
# machine, because the build machine's kernel may have no AF_CAN (docs/heave-rig.md, "Running on a
# real CAN interface"). The VM boots Debian 12's kernel with a small initramfs (busybox, the virtio,
# 9p and CAN modules of that same kernel) and takes this machine's / read-only over 9p as its root:
# the binaries under test, their libraries, iproute2 and can-utils are the host's own, so there is
# no image to build and nothing to loop-mount. test/vm/guest.sh runs inside it; its results come
# back through a second, writable 9p share and test/vm/check.sh asserts them here.
#
#   scripts/vm-test.sh [--flavour amd64|rt-amd64] [--mode full|soak] [--build DIR] [--out DIR] [--cache DIR] [--flaps N]
#   --mode: full (filters, learning run, link down/up, error frame, soak; amd64's default) or soak
#   (filters, devices and the realtime clock's jitter soak; rt-amd64's default: that kernel is run for its clock)
#   --build: the tree whose binaries run (build/ci); --out: the guest's results (BUILD/test/vm/FLAVOUR);
#   --cache: kernel packages and initramfs, kept between runs (BUILD/vm-cache); --flaps: the budget
#   learnt flaps before the link goes down (3; priming adds 4 to 6)
#
# Exit 0 pass, 1 fail, 2 bad usage, 77 skip (no qemu, no kernel package, no 9p in qemu).
set -euo pipefail

readonly BOOT_TIMEOUT_S=780        # the whole VM run, boot to power-off (emulated x86 is slow)
readonly VM_MEMORY_MB=1024
readonly VM_CPUS=2                 # heave-sim and heave-rig tick in lockstep: one vCPU each
# The modules the initramfs loads, in dependency order (the package ships no modules.dep: depmod
# runs at install time, and the kernel is never installed here).
readonly MODULES=(
  drivers/virtio/virtio_ring drivers/virtio/virtio drivers/virtio/virtio_pci_legacy_dev
  drivers/virtio/virtio_pci_modern_dev drivers/virtio/virtio_pci
  fs/netfs/netfs fs/fscache/fscache net/9p/9pnet net/9p/9pnet_virtio fs/9p/9p
  net/can/can net/can/can-raw drivers/net/can/dev/can-dev drivers/net/can/vcan
)

usage() { echo "usage: $0 [--flavour amd64|rt-amd64] [--mode full|soak] [--build DIR] [--out DIR] [--cache DIR] [--flaps N]" >&2; exit 2; }
skip() { echo "SKIP: $*" >&2; exit 77; }

ROOT=$(cd "$(dirname "$0")/.." && pwd)
FLAVOUR=amd64 MODE="" BUILD=$ROOT/build/ci OUT="" CACHE="" FLAPS=3
while [[ $# -gt 0 ]]; do
  case $1 in
    --flavour) FLAVOUR=${2:?}; shift 2 ;;
    --mode) MODE=${2:?}; shift 2 ;;
    --build) BUILD=$(cd "${2:?}" && pwd); shift 2 ;;
    --out) OUT=${2:?}; shift 2 ;;
    --cache) CACHE=${2:?}; shift 2 ;;
    --flaps) FLAPS=${2:?}; shift 2 ;;
    *) usage ;;
  esac
done
[[ $FLAVOUR == amd64 || $FLAVOUR == rt-amd64 ]] || { echo "--flavour: '$FLAVOUR' is neither amd64 nor rt-amd64" >&2; exit 2; }
[[ -n $MODE ]] || { [[ $FLAVOUR == amd64 ]] && MODE=full || MODE=soak; }
[[ $MODE == full || $MODE == soak ]] || { echo "--mode: '$MODE' is neither full nor soak" >&2; exit 2; }
[[ $FLAPS =~ ^[0-9]+$ ]] && ((FLAPS >= 1 && FLAPS <= 200)) || { echo "--flaps: '$FLAPS' is not a count in 1..200" >&2; exit 2; }
OUT=${OUT:-$BUILD/test/vm/$FLAVOUR}
CACHE=${CACHE:-$BUILD/vm-cache}   # one download of each kernel package per build tree (and so per CI run)

for tool in qemu-system-x86_64 busybox cpio dpkg-deb apt-get candump cansend; do
  command -v $tool >/dev/null || skip "$tool is missing (scripts/setup.sh --cross installs qemu-system-x86, busybox-static, cpio, can-utils)"
done
busybox --list | grep -x insmod >/dev/null || skip "this busybox has no insmod (install busybox-static)"
for bin in firmware/heave-rig sim/heave-sim host/heave test/e2e/heave_e2e_probe test/vm/vm_can_probe test/common/dbc_test; do
  [[ -x $BUILD/$bin ]] || { echo "FAIL: $BUILD/$bin is not built" >&2; exit 1; }
done

# The newest Debian 12 kernel of the flavour, as the metapackage names it, unpacked (kernel image and
# the few modules above only) without installing it.
fetch_kernel() {
  local meta=linux-image-$FLAVOUR pkg
  pkg=$(apt-cache depends "$meta" 2>/dev/null | sed -n "s/^ *Depends: \(linux-image-[0-9.]*-[0-9]*-$FLAVOUR\)\$/\1/p" | tail -n 1)
  [[ -n $pkg ]] || skip "apt knows no $meta (is Debian 12's main archive in the sources, and apt-get update run?)"
  KVER=${pkg#linux-image-}
  KDIR=$CACHE/$pkg
  [[ -s $KDIR/vmlinuz && -d $KDIR/modules ]] && return 0
  mkdir -p "$CACHE"
  chmod 777 "$CACHE"  # apt-get download runs as _apt
  if ! ls "$CACHE/${pkg}"_*.deb >/dev/null 2>&1; then
    echo "vm: downloading $pkg"
    (cd "$CACHE" && apt-get download -qq "$pkg") || skip "cannot download $pkg from the archive"
  fi
  local tmp=$CACHE/unpack.$$
  rm -rf "$tmp" && mkdir -p "$tmp"
  local members=("./boot/vmlinuz-$KVER")
  for m in "${MODULES[@]}"; do members+=("./lib/modules/$KVER/kernel/$m.ko"); done
  dpkg-deb --fsys-tarfile "$CACHE/${pkg}"_*.deb | tar -x -C "$tmp" "${members[@]}" ||
    { rm -rf "$tmp"; echo "FAIL: $pkg lacks one of: ${members[*]}" >&2; exit 1; }
  mkdir -p "$tmp/k/modules"
  mv "$tmp/boot/vmlinuz-$KVER" "$tmp/k/vmlinuz"
  for m in "${MODULES[@]}"; do mv "$tmp/lib/modules/$KVER/kernel/$m.ko" "$tmp/k/modules/"; done
  rm -rf "$KDIR" && mv "$tmp/k" "$KDIR" && rm -rf "$tmp"
}

# initramfs: static busybox, the modules, and an /init that mounts the host's / over 9p and runs the
# guest script chrooted into it, then powers off whatever happened.
make_initramfs() {
  local dir=$CACHE/initramfs-$KVER
  rm -rf "$dir" && mkdir -p "$dir"/{bin,dev,proc,sys,root,lib/modules}
  cp "$(command -v busybox)" "$dir/bin/busybox"
  cp "$KDIR"/modules/*.ko "$dir/lib/modules/"
  local names=()
  for m in "${MODULES[@]}"; do names+=("$(basename "$m")"); done
  echo "${names[*]}" > "$dir/modules.order"
  cp "$ROOT/test/vm/init.sh" "$dir/init"
  chmod 755 "$dir/init"
  (cd "$dir" && find . | cpio -o -H newc --quiet | gzip -1) > "$CACHE/initramfs-$KVER.cpio.gz"
  INITRD=$CACHE/initramfs-$KVER.cpio.gz
}

fetch_kernel
make_initramfs
rm -rf "$OUT" && mkdir -p "$OUT"
OUT=$(cd "$OUT" && pwd)  # the guest mounts it at the same, absolute, path

# Plain emulation (TCG) by default: the same on every machine, and a /dev/kvm that is present but
# unusable (as on this project's build machine) hangs qemu at boot instead of failing.
# HEAVE_VM_ACCEL=kvm opts in where KVM works.
accel=(-accel "${HEAVE_VM_ACCEL:-tcg,thread=multi}")
echo "vm: booting $KVER (${accel[*]}), guest results in $OUT"
t0=$(date +%s%N)
set +e
timeout --kill-after=10 $BOOT_TIMEOUT_S qemu-system-x86_64 "${accel[@]}" -cpu max -m $VM_MEMORY_MB -smp $VM_CPUS \
  -nographic -no-reboot -nic none \
  -kernel "$KDIR/vmlinuz" -initrd "$INITRD" \
  -append "console=ttyS0 panic=-1 quiet loglevel=4 heave_out=$OUT heave_guest=$ROOT/test/vm/guest.sh heave_build=$BUILD heave_flaps=$FLAPS heave_mode=$MODE" \
  -virtfs "local,path=/,mount_tag=hostroot,security_model=none,readonly=on,multidevs=remap" \
  -virtfs "local,path=$OUT,mount_tag=heaveout,security_model=none,multidevs=remap" \
  </dev/null > "$OUT/console.log" 2>&1
qemu_rc=$?
set -e
t1=$(date +%s%N)
wall_s=$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.1f", (b - a) / 1e9 }')
echo "vm: qemu exited $qemu_rc after $wall_s s"
if ((qemu_rc == 124 || qemu_rc == 137)); then
  tail -n 40 "$OUT/console.log" >&2
  echo "FAIL: the VM did not power off within $BOOT_TIMEOUT_S s" >&2
  exit 1
fi
if grep -q "'virtio-9p-pci' is not a valid device\|There is no option group 'virtfs'" "$OUT/console.log"; then
  skip "this qemu has no 9p (virtfs) support"
fi
exec "$ROOT/test/vm/check.sh" "$OUT" "$BUILD" "$FLAVOUR" "$MODE" "$wall_s"
