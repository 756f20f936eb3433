#!/usr/bin/env bash
# heave-deploy: install heave-rig on a rig target over ssh, restart it, and confirm over LCM.
#   scripts/deploy.sh --target root@rig [--arch aarch64|i686|x86_64] [--config rig.toml]
#                     [--defaults heave-rig.default] [--package heave-rig_*.deb] [--force] [--host-key FILE]
#   scripts/deploy.sh --target root@rig --rollback [--force]
# Steps: ask the rig over LCM for its state (refuse while RUNNING, CENTERING or STOPPING unless
# --force), build or pick the package, copy it over ssh, install it (the target keeps the previous
# package for --rollback), restart the service, wait for HEAVE_STATUS with the new version, then
# fetch the rig's HMAC key into --host-key (default ~/.config/heave/rig.key) unless it exists.
# Exit: 0 deployed and heard; 1 failed; 2 bad usage; 3 refused (rig busy); 4 installed but silent.
set -euo pipefail

usage() { sed -n '2,10p' "$0" | sed 's/^# \{0,1\}//'; }
die() { echo "heave-deploy: $1" >&2; exit "${2:-1}"; }

here=$(cd "$(dirname "$(readlink -f "$0")")" && pwd)
src=$(cd "$here/.." && pwd)
remote_script=$here/deploy-remote.sh
[[ -f $remote_script ]] || remote_script=/usr/share/heave/deploy-remote.sh

target="" arch="" config="" defaults="" package="" rollback=0 force=0
lcm_url=${HEAVE_LCM_URL:-udpm://239.255.76.67:7667?ttl=1}
status_timeout=20 probe_timeout=2
ssh_opts=(-o BatchMode=yes -o ConnectTimeout=10)
heave_bin=${HEAVE_BIN:-}
host_key=${XDG_CONFIG_HOME:-${HOME:-/root}/.config}/heave/rig.key
while [[ $# -gt 0 ]]; do
  case "$1" in
    --target) target=${2:?--target needs user@host}; shift 2 ;;
    --arch) arch=${2:?--arch needs aarch64, i686 or x86_64}; shift 2 ;;
    --config) config=${2:?--config needs a rig.toml}; shift 2 ;;
    --defaults) defaults=${2:?--defaults needs a file of HEAVE_RIG_ARGS}; shift 2 ;;
    --package) package=${2:?--package needs a .deb}; shift 2 ;;
    --lcm-url) lcm_url=${2:?--lcm-url needs a URL}; shift 2 ;;
    --status-timeout) status_timeout=${2:?--status-timeout needs seconds}; shift 2 ;;
    --probe-timeout) probe_timeout=${2:?--probe-timeout needs seconds}; shift 2 ;;
    --ssh-option|-o) ssh_opts+=(-o "${2:?-o needs an ssh option}"); shift 2 ;;
    --ssh-key|-i) ssh_opts+=(-i "${2:?-i needs a key file}"); shift 2 ;;
    --port|-p) ssh_opts+=(-p "${2:?-p needs a port}"); shift 2 ;;
    --heave) heave_bin=${2:?--heave needs the heave binary}; shift 2 ;;
    --host-key) host_key=${2:?--host-key needs a file}; shift 2 ;;
    --no-host-key) host_key=""; shift ;;
    --rollback) rollback=1; shift ;;
    --force) force=1; shift ;;
    -h|--help) usage; exit 0 ;;
    *) usage >&2; die "unknown option '$1'" 2 ;;
  esac
done
[[ -n $target ]] || { usage >&2; die "--target user@host is required" 2; }
[[ $status_timeout =~ ^[0-9]+(\.[0-9]+)?$ ]] || die "--status-timeout '$status_timeout' is not a number of seconds" 2
[[ -z $config || -f $config ]] || die "--config '$config' does not exist" 2
[[ -z $defaults || -f $defaults ]] || die "--defaults '$defaults' does not exist" 2
[[ -z $package || -f $package ]] || die "--package '$package' does not exist" 2
if [[ -z $heave_bin ]]; then
  for c in "$src/build/default/host/heave" "$src/build/ci/host/heave" "$(command -v heave || true)"; do
    [[ -n $c && -x $c ]] && { heave_bin=$c; break; }
  done
fi
[[ -n $heave_bin && -x $heave_bin ]] || die "no heave binary to read HEAVE_STATUS with: build it or pass --heave PATH" 2

on_target() { ssh "${ssh_opts[@]}" "$target" "$@"; }
# The target side runs as root: directly for root@, through sudo (no password prompt) otherwise.
as_root=""
[[ $target == root@* ]] || as_root="sudo -n"
# ssh joins its arguments into one command line: quote each (an empty one must survive).
remote() { on_target "$as_root sh -s -- $(printf '%q ' "$@")" <"$remote_script"; }

# 1. Is the rig busy? Its status says (nothing heard = not running heave-rig, or not on this URL).
status=$("$heave_bin" rig-status --lcm-url "$lcm_url" --timeout "$probe_timeout" 2>/dev/null || true)
state=$(sed -n 's/^state=//p' <<<"$status")
echo "heave-deploy: rig state before: ${state:-no status heard} $(sed -n 's/^version=//p' <<<"$status")"
case "$state" in
  RUNNING|CENTERING|STOPPING)
    if [[ $force -eq 0 ]]; then
      die "refusing: the rig is $state (a learning run or the crank is moving); stop it first or pass --force" 3
    fi
    echo "heave-deploy: --force: deploying although the rig is $state (SIGTERM stops it safely)" ;;
esac

# 2. What the target is and what it has.
info=$(remote info) || die "cannot reach $target over ssh (ssh ${ssh_opts[*]} $target)"
target_arch=$(sed -n 's/^arch=//p' <<<"$info")
echo "heave-deploy: $target: $target_arch, heave-rig $(sed -n 's/^installed=//p' <<<"$info" | sed 's/^$/not installed/')," \
     "kept: $(sed -n 's/^previous=//p' <<<"$info" | sed 's/^$/none/'), init: $(sed -n 's/^init=//p' <<<"$info")"

if [[ $rollback -eq 1 ]]; then
  remote rollback || die "rollback failed on $target"
else
  declare -A deb_arch_of=([aarch64]=arm64 [i686]=i386 [x86_64]=amd64)
  declare -A arch_of=([arm64]=aarch64 [i386]=i686 [amd64]=x86_64)
  [[ -n $arch ]] || arch=${arch_of[$target_arch]:-}
  [[ -n ${deb_arch_of[$arch]:-} ]] || die "--arch '$arch' unknown: expected aarch64, i686 or x86_64" 2
  deb_arch=${deb_arch_of[$arch]}
  [[ $deb_arch == "$target_arch" ]] || die "--arch $arch builds $deb_arch but $target is $target_arch" 2
  # 3. The package: given, or built from this tree (cross trees come from cmake/toolchains/).
  if [[ -z $package ]]; then
    build=$src/build/deploy-$arch
    toolchain=()
    [[ $arch == x86_64 ]] || toolchain=(--toolchain "$src/cmake/toolchains/$arch-linux-gnu.cmake")
    echo "heave-deploy: building heave-rig for $arch in $build"
    cmake -S "$src" -B "$build" -G Ninja "${toolchain[@]}" -DCMAKE_BUILD_TYPE=Release -DHEAVE_BUILD_HOST=OFF \
          -DHEAVE_BUILD_TESTS=OFF -DHEAVE_BUILD_BENCH=OFF >/dev/null
    cmake --build "$build" --target heave-rig -j "${HEAVE_DEPLOY_JOBS:-2}"
    (cd "$build" && cpack -G DEB -D CPACK_COMPONENTS_ALL=rig -B "$build/packages" >/dev/null)
    package=$(ls -t "$build"/packages/heave-rig_*_"$deb_arch".deb | head -1)
  fi
  pkg_arch=$(dpkg-deb -f "$package" Architecture)
  [[ $pkg_arch == "$target_arch" ]] || die "$package is for $pkg_arch but $target is $target_arch" 2
  version=$(dpkg-deb -f "$package" Version)
  echo "heave-deploy: copying $(basename "$package") ($version) to $target"
  stamp=/tmp/heave-deploy.$$
  on_target "cat > $stamp.deb" <"$package" || die "copy to $target failed"
  args=(install "$stamp.deb" "" "")
  if [[ -n $config ]]; then on_target "cat > $stamp.toml" <"$config"; args[2]=$stamp.toml; fi
  if [[ -n $defaults ]]; then on_target "cat > $stamp.default" <"$defaults"; args[3]=$stamp.default; fi
  remote "${args[@]}" || die "install failed on $target"
fi

# 4. The new firmware must come up and say so over LCM, with the version now installed.
installed=$(remote info | sed -n 's/^installed=//p')
upstream=${installed%-*}
echo "heave-deploy: waiting up to ${status_timeout} s for HEAVE_STATUS from heave-rig $upstream"
if ! status=$("$heave_bin" rig-status --lcm-url "$lcm_url" --timeout "$status_timeout" --expect-version "heave-rig $upstream"); then
  die "heave-rig $installed is installed on $target but no HEAVE_STATUS with that version arrived on $lcm_url" 4
fi
echo "heave-deploy: $target runs $(sed -n 's/^version=//p' <<<"$status"), state $(sed -n 's/^state=//p' <<<"$status")"

# 5. The host signs with the key the package made on the rig (docs/hardening.md), fetched over this
# same ssh: heave keygen --from checks it is a key and writes it with mode 600.
if [[ -n $host_key && $rollback -eq 0 ]]; then
  if [[ -e $host_key ]]; then
    echo "heave-deploy: host key $host_key kept (remove it, or run heave keygen --from, to fetch the rig's again)"
  else
    keygen_ssh=()
    for a in "${ssh_opts[@]}"; do keygen_ssh+=("--ssh-arg=$a"); done
    "$heave_bin" keygen --from "$target" --out "$host_key" "${keygen_ssh[@]}" ||
      die "heave-rig is installed on $target, but its key could not be fetched into $host_key"
  fi
fi
