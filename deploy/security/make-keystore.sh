#!/usr/bin/env bash
# Makes a DDS-Security keystore with openssl: a CA (ECDSA P-256), one identity (certificate +
# private key) per service instance, a governance document and one permissions document per
# identity, both S/MIME-signed by the CA. docs/security.md says how to use and rotate it.
#   deploy/security/make-keystore.sh --out DIR [--host H] [--workers N]
#        [--identity NAME=ROLE]... [--no-defaults] [--days D] [--force] [--new-ca]
#        [--revoke NAME]...
#   --out DIR            the keystore (created); rerunning with the same DIR keeps every key and
#                        certificate and only adds what is missing (idempotent)
#   --host H             the host of the default identities (default: this host's name)
#   --workers N          default worker identities physics-H-1..N (default 4)
#   --identity NAME=ROLE one more identity (repeatable); NAME is the service id (--id), ROLE one
#                        of: learner worker generator logger bridge commander operator observer
#   --no-defaults        only the --identity ones
#   --days D             validity of new certificates and permissions (default 365)
#   --force              replace the keys and certificates of the identities named (rotation)
#   --new-ca             replace the CA too (then every identity named is issued anew; the
#                        others no longer authenticate: name them all)
#   --revoke NAME        put identity NAME's current certificate on the CA's revocation list
#                        (repeatable; needs the CA key; naming one already revoked changes
#                        nothing). It is revoked before --force issues NAME anew, so
#                        "--revoke NAME --force --identity NAME=ROLE" replaces a stolen one.
#                        Services read public/crl.pem when they start: copy public/ to every
#                        host and restart its services (docs/security.md, Revoking an identity)
# Default identities, matching deploy/up.sh's ids on host H: generator-H, logger-H, learner-H,
# physics-H-1..N, arm-bridge-H (bridge), and for the tools imp-ps, imp-tail (observer) and
# imp-live (operator).
# Layout of DIR:
#   private/ca.key.pem            the CA's key: keep it off the lab's hosts (needed only here)
#   public/ca.cert.pem            identity CA and permissions CA (one CA for both)
#   public/governance.xml|.p7s    the domain rules (signed)
#   public/crl.pem                the CA's certificate revocation list (signed; empty at first)
#   private/revoked.txt           what it lists: openssl ca's database of revoked certificates
#   identities/NAME/{cert.pem,key.pem,permissions.xml,permissions.p7s,role}
# A host needs public/ and identities/NAME/ of the services it runs, nothing else.
# Exit 0 done, 2 bad usage, 1 an openssl step failed.
set -euo pipefail
out="" host="" workers=4 defaults=1 days=365 force=0 renew_ca=0
extra=() revokes=()
usage() { sed -n '2,36p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; }
while [ $# -gt 0 ]; do
  case "$1" in
    --out) out=${2:?--out needs a directory}; shift ;;
    --host) host=${2:?--host needs a name}; shift ;;
    --workers) workers=${2:?--workers needs a number}; shift ;;
    --identity) extra+=("${2:?--identity needs NAME=ROLE}"); shift ;;
    --no-defaults) defaults=0 ;;
    --days) days=${2:?--days needs a number}; shift ;;
    --force) force=1 ;;
    --new-ca) renew_ca=1 ;;
    --revoke) revokes+=("${2:?--revoke needs an identity NAME}"); shift ;;
    -h|--help) usage; exit 0 ;;
    *) echo "make-keystore.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
  shift
done
[ -n "$out" ] || { echo "make-keystore.sh: --out DIR is required (see --help)" >&2; exit 2; }
[[ "$workers" =~ ^[0-9]+$ ]] || { echo "make-keystore.sh: --workers expects a number, got '$workers'" >&2; exit 2; }
[[ "$days" =~ ^[0-9]+$ && "$days" -ge 1 ]] || { echo "make-keystore.sh: --days expects a number >= 1, got '$days'" >&2; exit 2; }
command -v openssl >/dev/null || { echo "make-keystore.sh: openssl not found (apt-get install openssl)" >&2; exit 2; }
[ -n "$host" ] || host=$(hostname)

# What each role may publish. Every authenticated participant may subscribe to every imp/
# topic and publish its status and logs; nothing else is allowed (default DENY).
declare -A publish=(
  [learner]="imp/scene imp/policy imp/trajectory/request imp/trajectory imp/episode/request imp/learner/progress"
  [worker]="imp/episode/result imp/arm/state imp/arm/status"
  [generator]="imp/trajectory"
  [logger]=""
  [bridge]="imp/arm/state imp/arm/status"
  [commander]="imp/arm/command imp/arm/setpoint"
  [operator]="imp/arm/command imp/arm/setpoint imp/arm/estop"
  [observer]=""
)
everyone="imp/service/status imp/log"

identities=()  # NAME=ROLE
if [ "$defaults" = 1 ]; then
  identities+=("generator-$host=generator" "logger-$host=logger" "learner-$host=learner"
               "arm-bridge-$host=bridge" "imp-ps=observer" "imp-tail=observer" "imp-live=operator")
  for i in $(seq 1 "$workers"); do identities+=("physics-$host-$i=worker"); done
fi
identities+=("${extra[@]}")
[ "${#identities[@]}" -gt 0 ] || [ "${#revokes[@]}" -gt 0 ] || { echo "make-keystore.sh: no identities to make" >&2; exit 2; }
for entry in "${identities[@]}"; do
  name=${entry%%=*} role=${entry#*=}
  [[ "$entry" == *=* && "$name" =~ ^[A-Za-z0-9._-]{1,64}$ ]] || {
    echo "make-keystore.sh: identity '$entry': expected NAME=ROLE, NAME of 1..64 letters, digits, . _ -" >&2; exit 2; }
  [ -n "${publish[$role]+x}" ] || {
    echo "make-keystore.sh: identity '$name': unknown role '$role' (learner worker generator logger bridge commander operator observer)" >&2; exit 2; }
done
for name in "${revokes[@]}"; do
  [[ "$name" =~ ^[A-Za-z0-9._-]{1,64}$ ]] || {
    echo "make-keystore.sh: --revoke '$name': expected a NAME of 1..64 letters, digits, . _ -" >&2; exit 2; }
done
if [ "${#revokes[@]}" -gt 0 ]; then
  # A new CA already cuts off every certificate of the old one (and starts an empty list).
  [ "$renew_ca" = 0 ] || { echo "make-keystore.sh: --revoke with --new-ca: the new CA already refuses every certificate of the old one; revoke nothing" >&2; exit 2; }
  # Without this check a missing key would fall through to making a new CA below.
  [ -f "$out/private/ca.key.pem" ] || {
    echo "make-keystore.sh: --revoke: no CA key $out/private/ca.key.pem: revoke where the CA key is kept" >&2; exit 2; }
  for name in "${revokes[@]}"; do
    [ -f "$out/identities/$name/cert.pem" ] || {
      echo "make-keystore.sh: --revoke: no identity '$name' in $out/identities (has: $(ls "$out/identities" 2>/dev/null | paste -sd' ' -))" >&2; exit 2; }
  done
fi

umask 077
mkdir -p "$out/private" "$out/public" "$out/identities"
chmod 755 "$out" "$out/public" "$out/identities"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
ossl() { openssl "$@" 2>"$tmp/err" || { echo "make-keystore.sh: openssl $1 failed: $(cat "$tmp/err")" >&2; exit 1; }; }
now=$(date -u +%Y-%m-%dT%H:%M:%S)
until_=$(date -u -d "+$days days" +%Y-%m-%dT%H:%M:%S)

ca_key="$out/private/ca.key.pem" ca_cert="$out/public/ca.cert.pem"
new_ca=0
if [ -f "$ca_key" ] && [ -f "$ca_cert" ] && [ "$renew_ca" = 0 ]; then
  :  # kept
elif [ -f "$ca_key" ] && [ "$renew_ca" = 0 ]; then
  echo "make-keystore.sh: $ca_key exists without $ca_cert: refusing to replace the CA key (--new-ca)" >&2; exit 2
else
  ossl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:P-256 -out "$ca_key"
  # The CA signs identities and documents for 10 years; identities expire after --days.
  ossl req -x509 -new -key "$ca_key" -sha256 -days 3650 -subj "/O=imp/CN=imp CA" \
    -addext "basicConstraints=critical,CA:TRUE" -addext "keyUsage=critical,keyCertSign,cRLSign,digitalSignature" \
    -out "$ca_cert"
  new_ca=1
  echo "make-keystore.sh: new CA $ca_cert: every identity is issued anew" >&2
fi
chmod 644 "$ca_cert"

# sign_doc XML P7S: S/MIME-sign XML with the CA unless P7S already signs the same text with it.
sign_doc() {
  local xml=$1 p7s=$2
  if [ -f "$p7s" ] && [ "$new_ca" = 0 ] &&
     openssl smime -verify -text -in "$p7s" -CAfile "$ca_cert" -out "$tmp/signed" 2>/dev/null &&
     cmp -s <(tr -d '\r' <"$tmp/signed") "$xml"; then
    return 0
  fi
  ossl smime -sign -in "$xml" -text -out "$p7s" -signer "$ca_cert" -inkey "$ca_key"
  chmod 644 "$p7s"
}

# Governance: authentication required (no unauthenticated participant is matched), join
# access control, discovery and liveliness encrypted, every RTPS message signed, every
# topic's data and metadata encrypted, read and write access control on every topic
# (what SROS2's default governance sets).
gov="$out/public/governance.xml"
cat >"$tmp/governance.xml" <<'EOF'
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains><id_range><min>0</min><max>232</max></id_range></domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>SIGN</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
EOF
cmp -s "$tmp/governance.xml" "$gov" 2>/dev/null || { cp "$tmp/governance.xml" "$gov"; chmod 644 "$gov"; }
sign_doc "$gov" "$out/public/governance.p7s"

# Revocation: private/revoked.txt is openssl ca's database ("R" lines: expiry, revocation
# date, serial, subject), kept because the certificates are issued with random serials and no
# database. public/crl.pem always exists, so that every service loads a CRL and a later
# revocation only means copying public/ again. Fast DDS then refuses, in each handshake, a
# certificate on the list (and every certificate if the CRL is expired or not the CA's, hence
# a next update at the CA's own expiry and a fresh list with a new CA).
db="$out/private/revoked.txt" crl="$out/public/crl.pem"
[ "$new_ca" = 0 ] || rm -f "$db" "$crl"
touch "$db"
revoked_now=0
for name in "${revokes[@]}"; do
  cert="$out/identities/$name/cert.pem"
  openssl verify -CAfile "$ca_cert" "$cert" >/dev/null 2>&1 || {
    echo "make-keystore.sh: --revoke $name: its certificate is not this CA's (already refused): nothing to revoke" >&2; continue; }
  serial=$(openssl x509 -in "$cert" -noout -serial | cut -d= -f2)
  if grep -q "^R	[^	]*	[^	]*	$serial	" "$db"; then continue; fi
  expiry=$(date -u -d "$(openssl x509 -in "$cert" -noout -enddate | cut -d= -f2)" +%y%m%d%H%M%SZ)
  printf 'R\t%s\t%s\t%s\tunknown\t/O=imp/CN=%s\n' "$expiry" "$(date -u +%y%m%d%H%M%SZ)" "$serial" "$name" >>"$db"
  echo "make-keystore.sh: revoked identity $name (certificate serial $serial)" >&2
  revoked_now=$((revoked_now + 1))
done
if [ ! -f "$crl" ] || [ "$revoked_now" -gt 0 ]; then
  ca_end=$(date -u -d "$(openssl x509 -in "$ca_cert" -noout -enddate | cut -d= -f2)" +%s)
  crl_days=$(( (ca_end - $(date -u +%s)) / 86400 ))
  [ "$crl_days" -ge 1 ] || crl_days=1
  printf '[ca]\ndefault_ca=imp\n[imp]\ndatabase=%s\ndefault_md=sha256\ndefault_crl_days=%s\n' \
    "$db" "$crl_days" >"$tmp/ca.cnf"
  ossl ca -gencrl -config "$tmp/ca.cnf" -cert "$ca_cert" -keyfile "$ca_key" -out "$tmp/crl.pem"
  mv "$tmp/crl.pem" "$crl"
fi
chmod 644 "$crl"

topics_xml() {  # topics_xml TOPIC...: <topic> elements
  local t
  for t in "$@"; do printf '            <topic>%s</topic>\n' "$t"; done
}

made=0 kept=0
for entry in "${identities[@]}"; do
  name=${entry%%=*} role=${entry#*=}
  d="$out/identities/$name"
  mkdir -p "$d"
  chmod 755 "$d"
  if [ -f "$d/role" ] && [ "$(cat "$d/role")" != "$role" ] && [ "$force" != 1 ]; then
    echo "make-keystore.sh: identity '$name' has role $(cat "$d/role"), not $role: refusing to change it (--force)" >&2; exit 2
  fi
  if [ -f "$d/key.pem" ] && [ -f "$d/cert.pem" ] && [ "$force" != 1 ] && [ "$new_ca" = 0 ]; then
    kept=$((kept + 1))
  else
    if [ -f "$d/key.pem" ] && [ "$force" != 1 ] && [ "$new_ca" = 0 ]; then
      echo "make-keystore.sh: $d/key.pem exists without its certificate: refusing to replace it (--force)" >&2; exit 2
    fi
    ossl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:P-256 -out "$d/key.pem"
    ossl req -new -key "$d/key.pem" -subj "/O=imp/CN=$name" -out "$tmp/$name.csr"
    printf 'basicConstraints=critical,CA:FALSE\nkeyUsage=critical,digitalSignature,keyAgreement\n' >"$tmp/ext"
    ossl x509 -req -in "$tmp/$name.csr" -CA "$ca_cert" -CAkey "$ca_key" -sha256 -days "$days" \
      -set_serial "0x$(openssl rand -hex 16)" -extfile "$tmp/ext" -out "$d/cert.pem"
    chmod 600 "$d/key.pem"
    chmod 644 "$d/cert.pem"
    made=$((made + 1))
  fi
  echo "$role" >"$d/role"
  chmod 644 "$d/role"
  # The permissions' validity follows the certificate's, so that a rerun writes the same text.
  not_before=$(date -u -d "$(openssl x509 -in "$d/cert.pem" -noout -startdate | cut -d= -f2)" +%Y-%m-%dT%H:%M:%S)
  not_after=$(date -u -d "$(openssl x509 -in "$d/cert.pem" -noout -enddate | cut -d= -f2)" +%Y-%m-%dT%H:%M:%S)
  # shellcheck disable=SC2086  # the topic lists are space-separated on purpose
  {
    cat <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="$name">
      <subject_name>CN=$name,O=imp</subject_name>
      <validity>
        <not_before>$not_before</not_before>
        <not_after>$not_after</not_after>
      </validity>
      <allow_rule>
        <domains><id_range><min>0</min><max>232</max></id_range></domains>
        <publish>
          <topics>
$(topics_xml $everyone ${publish[$role]})
          </topics>
        </publish>
        <subscribe>
          <topics>
            <topic>imp/*</topic>
          </topics>
        </subscribe>
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
EOF
  } >"$tmp/permissions.xml"
  cmp -s "$tmp/permissions.xml" "$d/permissions.xml" 2>/dev/null || cp "$tmp/permissions.xml" "$d/permissions.xml"
  chmod 644 "$d/permissions.xml"
  sign_doc "$d/permissions.xml" "$d/permissions.p7s"
done
echo "make-keystore.sh: $out: ${#identities[@]} identities ($made new, $kept kept), governance and permissions signed by $ca_cert, $(grep -c '^R' "$db" || true) certificate(s) revoked in $crl" >&2
