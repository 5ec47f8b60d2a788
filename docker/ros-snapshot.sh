#!/bin/bash
# Take every ROS package from one dated snapshot of the ROS 2 apt repository, not the live one.
#
#   ros-snapshot.sh DATE FINGERPRINT        e.g. 2026-10-05 4B63CF8FDE49746E98FA01DDAD19BAB3CBF125EA
#
# Removes the live packages.ros.org source of the base image and adds
# http://snapshots.ros.org/jazzy/DATE/ubuntu (noble main), signed by the ROS snapshot key. The key
# is fetched from keyserver.ubuntu.com and accepted only if its fingerprint is FINGERPRINT, unless
# /etc/apt/keyrings/ros-snapshots.gpg is there already (the final stage copies the build stage's).
# Ubuntu's own packages still come from the base image's noble archive.
set -euo pipefail

die() {
  echo "ros-snapshot: $*" >&2
  exit 1
}

(($# == 2)) || die 'usage: ros-snapshot.sh DATE FINGERPRINT'
date=$1
fingerprint=$2
keyring=/etc/apt/keyrings/ros-snapshots.gpg
[[ $date =~ ^[0-9]{4}-[0-9]{2}-[0-9]{2}$ ]] || die "snapshot date '$date': expected YYYY-MM-DD"
[[ $fingerprint =~ ^[0-9A-F]{40}$ ]] || die "fingerprint '$fingerprint': expected 40 hex digits"

dpkg --purge ros2-apt-source > /dev/null 2>&1 || true
rm -f /etc/apt/sources.list.d/ros2.list /etc/apt/sources.list.d/ros2.sources \
  /etc/apt/sources.list.d/ros2-latest.list

if [[ ! -s $keyring ]]; then
  apt-get update
  apt-get install -y --no-install-recommends ca-certificates curl gnupg
  GNUPGHOME=$(mktemp -d)
  export GNUPGHOME
  curl -fsSL -o "$GNUPGHOME/key.asc" \
    "https://keyserver.ubuntu.com/pks/lookup?op=get&options=mr&search=0x$fingerprint"
  listing=$(gpg --batch --with-colons --import-options show-only --import "$GNUPGHOME/key.asc")
  keys=$(grep -c '^pub:' <<< "$listing" || true)
  got=$(awk -F: '$1 == "fpr" {print $10; exit}' <<< "$listing")
  if ((keys != 1)) || [[ $got != "$fingerprint" ]]; then
    die "the keyserver's key is ${got:-none} ($keys keys), expected $fingerprint"
  fi
  mkdir -p "$(dirname "$keyring")"
  gpg --batch --dearmor < "$GNUPGHOME/key.asc" > "$keyring"
  rm -rf "$GNUPGHOME"
  rm -rf /var/lib/apt/lists/*
fi

cat > /etc/apt/sources.list.d/ros2-snapshot.sources << EOF
Types: deb
URIs: http://snapshots.ros.org/jazzy/$date/ubuntu
Suites: noble
Components: main
Signed-By: $keyring
EOF
if grep -rqs 'packages\.ros\.org' /etc/apt/sources.list /etc/apt/sources.list.d; then
  die 'a packages.ros.org source is left'
fi
echo "ros-snapshot: ROS packages from snapshots.ros.org/jazzy/$date"
