#!/bin/busybox sh
# /init of the VM's initramfs (scripts/vm-test.sh): load the kernel's own virtio, 9p and CAN modules,
# mount the host's / read-only as the root and the results folder writable at its host path, run the
# guest script chrooted there, and power off whatever it did. The kernel passes heave_* from its
# command line as environment variables. Every line the host asserts starts with "VM:".
/bin/busybox --install -s /bin
export PATH=/bin
mount -t proc proc /proc
mount -t sysfs sys /sys
mount -t devtmpfs dev /dev
echo "VM: up after $(cut -d' ' -f1 /proc/uptime) s, kernel $(uname -r)"
for m in $(cat /modules.order); do
  insmod "/lib/modules/$m.ko" || echo "VM: insmod $m failed"
done
opts=trans=virtio,version=9p2000.L,msize=262144
# The root is read-only and nothing changes it during the run: let the guest cache it (every uncached
# lookup is a round trip to qemu, and starting bash alone makes hundreds).
if ! mount -t 9p -o "$opts,ro,cache=loose" hostroot /root; then
  echo "VM: cannot mount the host's root over 9p"
  poweroff -f
fi
mount -t 9p -o "$opts" heaveout "/root$heave_out" || echo "VM: cannot mount the results share at $heave_out"
mount -t proc proc /root/proc
mount -t sysfs sys /root/sys
mount -t devtmpfs dev /root/dev
mkdir -p /root/dev/pts /root/dev/shm 2>/dev/null
mount -t devpts devpts /root/dev/pts
ln -s /proc/self/fd /root/dev/fd  # udev would make these; bash's <(...) needs /dev/fd
ln -s /proc/self/fd/0 /root/dev/stdin
ln -s /proc/self/fd/1 /root/dev/stdout
ln -s /proc/self/fd/2 /root/dev/stderr
# Scratch space the read-only root lacks. /run always gets a tmpfs (the guest's key and HOME live
# there); /tmp and /var/tmp only when no path the guest needs lies under them: a tree cloned under
# /tmp (as CI may) must stay visible.
mount -t tmpfs tmpfs /root/run
mount -t tmpfs tmpfs /root/dev/shm
for d in /tmp /var/tmp; do
  case "$heave_guest:$heave_build:$heave_out" in
    "$d"/* | *:"$d"/* ) echo "VM: $d left as the host's (the tree is under it)" ;;
    *) mount -t tmpfs tmpfs "/root$d" ;;
  esac
done
mkdir -p /root/run/heave
if dmesg | grep -q "Hypervisor detected: KVM"; then echo "VM: accel kvm"; else echo "VM: accel tcg (emulated)"; fi
echo "VM: root mounted after $(cut -d' ' -f1 /proc/uptime) s"
chroot /root /usr/bin/env -i PATH=/usr/sbin:/usr/bin:/sbin:/bin HOME=/run/heave TMPDIR=/run/heave HEAVE_OUT="$heave_out" \
  HEAVE_BUILD="$heave_build" HEAVE_FLAPS="$heave_flaps" HEAVE_MODE="$heave_mode" /bin/bash "$heave_guest"
echo "VM: guest exited $?"
sync
poweroff -f
