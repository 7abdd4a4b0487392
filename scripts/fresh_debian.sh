#!/usr/bin/env bash
# The README on a fresh Debian: a minbase root file system with only
# ca-certificates, python3, git and make, then `make demo` and `make test` with
# Debian's own /usr/bin/python3, as a new user would run them.
#   scripts/fresh_debian.sh trixie|bookworm [demo|test|both]   (root; needs debootstrap and the Debian mirror)
# The pip settings (PIP_*) and the CA bundle of this machine are copied in.
set -euo pipefail
cd "$(dirname "$0")/.."
dist=${1:-trixie}
what=${2:-both}
root=$PWD/build/fresh-$dist  # absolute: debootstrap changes directory
command -v debootstrap >/dev/null || { apt-get update -qq && apt-get install -y -qq debootstrap; }
if [[ ! -x $root/usr/bin/python3 ]]; then
  debootstrap --variant=minbase --include=ca-certificates,python3,git,make "$dist" "$root" >/dev/null
fi
rm -rf "$root/src" && git clone -q . "$root/src"
cp /etc/ssl/certs/ca-certificates.crt "$root/etc/ssl/certs/ca-certificates.crt"
[[ -f /etc/pip.conf ]] && cp /etc/pip.conf "$root/etc/pip.conf"
[[ -d /etc/xdg/pip ]] && mkdir -p "$root/etc/xdg" && cp -r /etc/xdg/pip "$root/etc/xdg/"
cp /etc/resolv.conf "$root/etc/resolv.conf"
for fs in proc sys dev; do mountpoint -q "$root/$fs" || mount --bind "/$fs" "$root/$fs"; done
trap 'for fs in dev sys proc; do umount -l "$root/$fs" 2>/dev/null || true; done' EXIT
pip_env=$(env | grep '^PIP_' | sed 's/^/export /; s/=/="/; s/$/"/' || true)
steps=()
[[ $what == test ]] || steps+=("make demo")
[[ $what == demo ]] || steps+=("make test")
for step in "${steps[@]}"; do
  echo "fresh_debian.sh: $dist: $step"
  chroot "$root" /bin/bash -c "$pip_env; export HOME=/root PATH=/usr/sbin:/usr/bin:/sbin:/bin; cd /src && $step"
done
echo "fresh_debian.sh: $dist passed: ${steps[*]}"
