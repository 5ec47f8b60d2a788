#!/bin/bash
# The SROS2 keystore of the compose deployment, made on first start (docker/README.md, Security).
#
#   keystore.sh [--rotate]
#
# Environment: ROS_DOMAIN_ID (the deployment's domain), COHAB_ENCLAVES (the enclaves, e.g.
# "/cohab/belief_node /cohab/planner_node"), COHAB_KEYSTORE_CA (the keystore with the certificate
# authority's private key: a volume only this service mounts) and ROS_SECURITY_KEYSTORE (where
# the nodes find their enclaves: a volume they mount read-only).
#
# First start: `ros2 security create_keystore` makes a CA and signs docker/governance.xml for
# ROS_DOMAIN_ID (placed in the keystore beforehand, so it replaces sros2's default governance,
# which only signs RTPS messages); every enclave of COHAB_ENCLAVES missing from the keystore is
# made with `ros2 security create_enclave` (a private key, a certificate signed by the CA and
# permissions signed by it, allowing the enclave every topic and service of the domain). Later
# starts only add new enclaves. Then the enclaves (symlinks resolved, files readable by this
# user only) replace those in ROS_SECURITY_KEYSTORE: the CA's private key never leaves
# COHAB_KEYSTORE_CA.
#
# --rotate deletes the CA and every key and makes new ones; running nodes keep the old ones
# until they restart (docker compose up -d --force-recreate).
#
# A keystore made for another ROS_DOMAIN_ID, or whose governance does not encrypt everything, is
# refused with one line (exit 1): rotate it.
set -euo pipefail

die() {
  echo "keystore: $*" >&2
  exit 1
}

rotate=false
for arg in "$@"; do
  case $arg in
    --rotate) rotate=true ;;
    *) echo "usage: keystore.sh [--rotate] (enclaves come from COHAB_ENCLAVES)" >&2; exit 2 ;;
  esac
done

domain=${ROS_DOMAIN_ID:-}
if ! [[ $domain =~ ^[0-9]{1,3}$ ]] || ((10#$domain > 232)); then
  die "ROS_DOMAIN_ID '${domain}': expected an integer 0..232"
fi
domain=$((10#$domain))
ca_root=${COHAB_KEYSTORE_CA:?keystore: COHAB_KEYSTORE_CA is not set}
out=${ROS_SECURITY_KEYSTORE:?keystore: ROS_SECURITY_KEYSTORE is not set}
template=$(dirname "$(readlink -f "$0")")/governance.xml
[[ -f $template ]] || die "$template: no governance template"

read -r -a enclaves <<< "${COHAB_ENCLAVES:-}"
((${#enclaves[@]} > 0)) || die 'COHAB_ENCLAVES names no enclave'
((${#enclaves[@]} <= 100)) || die "COHAB_ENCLAVES names ${#enclaves[@]} enclaves (at most 100)"
for enclave in "${enclaves[@]}"; do
  [[ $enclave =~ ^(/[A-Za-z_][A-Za-z0-9_]*)+$ ]] \
    || die "enclave '$enclave': expected an absolute ROS name such as /cohab/planner_node"
done

ks=$ca_root/keystore
gov=$ks/enclaves/governance.xml
if $rotate && [[ -e $ks ]]; then
  rm -rf "$ks"
  echo "keystore: old CA and keys deleted"
fi

if [[ ! -f $ks/enclaves/governance.p7s ]]; then
  rm -rf "$ks"
  mkdir -p "$ks/enclaves"
  sed "s/@ROS_DOMAIN_ID@/$domain/" "$template" > "$gov"
  ros2 security create_keystore "$ks" > /dev/null || die "ros2 security create_keystore $ks failed"
  echo "keystore: new CA for ROS_DOMAIN_ID=$domain in $ks"
fi

# The governance signed in this keystore: this domain, every protection kind ENCRYPT.
made_for=$(sed -n 's#.*<id>\([0-9]*\)</id>.*#\1#p' "$gov" | head -n 1)
[[ $made_for == "$domain" ]] \
  || die "the keystore was made for ROS_DOMAIN_ID=${made_for:-?}, not $domain: run it with --rotate"
kinds=$(grep -c '_protection_kind>ENCRYPT<' "$gov" || true)
if grep -Eq '_protection_kind>(NONE|SIGN)' "$gov" || ((kinds != 5)); then
  die "$gov does not encrypt every protection kind: run it with --rotate"
fi

made=0
for enclave in "${enclaves[@]}"; do
  if [[ ! -f $ks/enclaves$enclave/cert.pem || ! -f $ks/enclaves$enclave/permissions.p7s ]]; then
    ros2 security create_enclave "$ks" "$enclave" > /dev/null \
      || die "ros2 security create_enclave $ks $enclave failed"
    made=$((made + 1))
  fi
  grep -q "<id>$domain</id>" "$ks/enclaves$enclave/permissions.xml" \
    || die "enclave $enclave has permissions for another domain: run it with --rotate"
done

# Publish: a fresh copy without symlinks, swapped in whole.
mkdir -p "$out"
rm -rf "$out/.enclaves.new" "$out/.enclaves.old"
cp -RL "$ks/enclaves" "$out/.enclaves.new"
chmod -R u=rwX,go= "$out/.enclaves.new"
if [[ -e $out/enclaves ]]; then
  mv "$out/enclaves" "$out/.enclaves.old"
fi
mv "$out/.enclaves.new" "$out/enclaves"
rm -rf "$out/.enclaves.old"
echo "keystore: ${#enclaves[@]} enclaves ($made new) for ROS_DOMAIN_ID=$domain in $out"
