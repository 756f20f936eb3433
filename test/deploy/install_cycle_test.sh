#!/usr/bin/env bash
# heave-rig's package in a throwaway Debian 12 root (debootstrap, cached): install, upgrade,
# remove, reinstall, purge; files, the service account, the unit's enablement and the conffiles.
source "$(dirname "$0")/lib.sh"
need_root
r1=$(deb heave-rig 1); r2=$(deb heave-rig 2)
ROOT=$(new_root)
trap 'drop_root "$ROOT"' EXIT
cp "$r1" "$ROOT/tmp/r1.deb"; cp "$r2" "$ROOT/tmp/r2.deb"
mount -t proc proc "$ROOT/proc"
v1=$(dpkg-deb -f "$r1" Version); v2=$(dpkg-deb -f "$r2" Version)
status() { in_root dpkg-query -W -f='${db:Status-Abbrev}${Version}' heave-rig 2>/dev/null || true; }
mode() { in_root stat -c '%a %U:%G' "$1"; }

echo "-- install $v1"
in_root dpkg -i /tmp/r1.deb
check "installed $v1" test "$(status)" = "ii $v1"
pw=$(in_root getent passwd heave-rig || true)
uid=$(cut -d: -f3 <<<"$pw")
check "user heave-rig exists" test -n "$pw"
check "user is a system account (uid $uid < 1000)" test "${uid:-9999}" -lt 1000
check "user cannot log in (nologin shell)" test "$(cut -d: -f7 <<<"$pw")" = /usr/sbin/nologin
check "group heave-rig exists" in_root getent group heave-rig
check "heave-rig runs in the root: --version" bash -c "chroot '$ROOT' /usr/bin/heave-rig --version | grep -q '^heave-rig '"
check "state dir /var/lib/heave-rig 750 heave-rig:heave-rig" test "$(mode /var/lib/heave-rig)" = "750 heave-rig:heave-rig"
check "/etc/heave/rig.toml 640 root:heave-rig" test "$(mode /etc/heave/rig.toml)" = "640 root:heave-rig"
check "/etc/default/heave-rig 640 root:heave-rig" test "$(mode /etc/default/heave-rig)" = "640 root:heave-rig"
check "rig key made at install: /etc/heave/rig.key 600 heave-rig:heave-rig" test "$(mode /etc/heave/rig.key)" = "600 heave-rig:heave-rig"
check "rig key is 32 bytes of hex" grep -Eqx '[0-9a-f]{64}' "$ROOT/etc/heave/rig.key"
key_before=$(cat "$ROOT/etc/heave/rig.key")
check "unit installed" test -f "$ROOT/lib/systemd/system/heave-rig.service"
conff=$(in_root dpkg-query -W -f='${Conffiles}' heave-rig)
check "dpkg knows /etc/heave/rig.toml as a conffile" grep -q "/etc/heave/rig.toml" <<<"$conff"
check "dpkg knows /etc/default/heave-rig as a conffile" grep -q "/etc/default/heave-rig" <<<"$conff"
if in_root sh -c 'command -v deb-systemd-helper' >/dev/null; then
  check "unit enabled for multi-user.target" test -L "$ROOT/etc/systemd/system/multi-user.target.wants/heave-rig.service"
else
  echo "note: no init-system-helpers in the root: enablement not checked"
fi

echo "-- local edit of the conffile, then upgrade to $v2"
echo "# site edit: kept across upgrades" >>"$ROOT/etc/heave/rig.toml"
sed -i 's/can0/can1/' "$ROOT/etc/default/heave-rig"
in_root dpkg -i /tmp/r2.deb </dev/null
check "upgraded to $v2" test "$(status)" = "ii $v2"
check "edited rig.toml kept on upgrade" grep -q "site edit" "$ROOT/etc/heave/rig.toml"
check "rig key kept on upgrade" test "$(cat "$ROOT/etc/heave/rig.key")" = "$key_before"
check "edited /etc/default/heave-rig kept on upgrade" grep -q "socketcan:can1" "$ROOT/etc/default/heave-rig"
check "same uid after upgrade" test "$(in_root getent passwd heave-rig | cut -d: -f3)" = "$uid"

echo "-- downgrade back to $v1 (what --rollback does)"
in_root dpkg -i /tmp/r1.deb </dev/null
check "downgraded to $v1" test "$(status)" = "ii $v1"
check "edited rig.toml kept on downgrade" grep -q "site edit" "$ROOT/etc/heave/rig.toml"

echo "-- remove"
in_root dpkg -r heave-rig
check "removed, config files left (rc)" test "$(status)" = "rc $v1"
check "binary gone" test ! -e "$ROOT/usr/bin/heave-rig"
check "unit gone" test ! -e "$ROOT/lib/systemd/system/heave-rig.service"
check "conffile kept on remove, with the edit" grep -q "site edit" "$ROOT/etc/heave/rig.toml"
check "user kept on remove" in_root getent passwd heave-rig

echo "-- reinstall $v2 over the kept config"
in_root dpkg -i /tmp/r2.deb </dev/null
check "reinstalled $v2" test "$(status)" = "ii $v2"
check "edit still there after reinstall" grep -q "site edit" "$ROOT/etc/heave/rig.toml"
check "same uid after reinstall" test "$(in_root getent passwd heave-rig | cut -d: -f3)" = "$uid"

echo "-- purge"
in_root dpkg -P heave-rig
check "purged: dpkg no longer knows it" test -z "$(status)"
check "conffiles gone on purge" test ! -e "$ROOT/etc/heave/rig.toml" -a ! -e "$ROOT/etc/default/heave-rig"
check "rig key gone on purge" test ! -e "$ROOT/etc/heave/rig.key"
check "/etc/heave gone on purge" test ! -e "$ROOT/etc/heave"
check "state dir gone on purge" test ! -e "$ROOT/var/lib/heave-rig"
check "user kept on purge (Debian practice, see postrm)" in_root getent passwd heave-rig
check "unit's enablement gone on purge" test ! -e "$ROOT/etc/systemd/system/multi-user.target.wants/heave-rig.service"
finish
