#!/usr/bin/env bash
# Makes a DDS Security test deployment for papertrack (docs/security.md): a short-lived test
# identity CA and permissions CA, one identity (key + certificate) per service role, the signed
# governance document, one signed permissions document per role, the identity CA's certificate
# revocation list, and one Cyclone DDS configuration per role: the project's loopback
# configuration (deploy/dds/loopback.xml) with a <Security> section naming that role's files and
# the revocation list. Everything goes to OUTDIR; nothing else is written.
#
# Usage: make_identities.sh [--days N] [--test-identities] OUTDIR
#        make_identities.sh --revoke NAME OUTDIR
#   --days N            validity of the CAs, certificates and permissions (default 30)
#   --test-identities   also make the identities the tests refuse: "expired" (a capture whose
#                       certificate expired in 2020) and "untrusted" (a capture whose certificate
#                       is signed by a CA nobody trusts) and "forged" (the capture's own identity
#                       with permissions to publish everything, signed by a CA of its own), and
#                       "revoked" (a capture whose certificate is on the revocation list)
#   --revoke NAME       revoke the certificate OUTDIR/NAME/cert.pem (made here before) and rewrite
#                       the identity CA's revocation list; nothing else changes. Cyclone reads the
#                       list when a participant is created: restart every process afterwards
# Afterwards: papertrack-<service> --config OUTDIR/<role>.xml (roles: capture modeller task robot
# monitor demo), or CYCLONEDDS_URI=file://OUTDIR/<role>.xml.
# The plugins (libdds_security_{auth,ac,crypto}.so) are looked up beside Cyclone's libddsc (and in
# its libddsc0debian/ folder, where Debian puts them), or in $PAPERTRACK_DDS_SECURITY_LIB_DIR.
set -euo pipefail

usage() {
  sed -n '/^# Usage/,/^# Afterwards/p' "$0" | sed 's/^# \{0,1\}//' >&2
  exit 2
}
fail() {
  echo "make_identities.sh: $*" >&2
  exit 1
}

days=30
test_identities=0
revoke_name=""
outdir=""
while [[ $# -gt 0 ]]; do
  case "$1" in
    --days)
      [[ $# -ge 2 && "$2" =~ ^[1-9][0-9]{0,3}$ ]] || fail "--days needs a number of days (1-9999)"
      days="$2"
      shift 2
      ;;
    --test-identities) test_identities=1; shift ;;
    --revoke)
      [[ $# -ge 2 && "$2" =~ ^[A-Za-z0-9_-]+$ ]] || fail "--revoke needs the name of an identity (its folder in OUTDIR)"
      revoke_name="$2"
      shift 2
      ;;
    -h | --help) usage ;;
    -*) fail "unknown option $1" ;;
    *)
      [[ -z "$outdir" ]] || fail "one OUTDIR only (got '$outdir' and '$1')"
      outdir="$1"
      shift
      ;;
  esac
done
[[ -n "$outdir" ]] || usage
command -v openssl >/dev/null || fail "openssl is not installed"

script_dir="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
loopback_xml="$script_dir/../dds/loopback.xml"
[[ -r "$loopback_xml" ]] || fail "cannot read $loopback_xml"

# The plugin folder: where libddsc is, or Debian's libddsc0debian/ beside it.
find_plugin_dir() {
  local candidates=()
  [[ -n "${PAPERTRACK_DDS_SECURITY_LIB_DIR:-}" ]] && candidates+=("$PAPERTRACK_DDS_SECURITY_LIB_DIR")
  local lib
  while read -r lib; do
    candidates+=("$(dirname "$lib")" "$(dirname "$lib")/libddsc0debian")
  done < <(ldconfig -p 2>/dev/null | awk '/libddsc\.so/ {print $NF}')
  local dir
  for dir in "${candidates[@]}"; do
    if [[ -r "$dir/libdds_security_auth.so" && -r "$dir/libdds_security_ac.so" &&
      -r "$dir/libdds_security_crypto.so" ]]; then
      (cd "$dir" && pwd)
      return 0
    fi
  done
  return 1
}
plugin_dir="$(find_plugin_dir)" ||
  fail "Cyclone's security plugins (libdds_security_auth.so, _ac, _crypto) not found beside libddsc; set PAPERTRACK_DDS_SECURITY_LIB_DIR"

[[ -z "$revoke_name" || -d "$outdir" ]] || fail "--revoke: no folder $outdir"
mkdir -p "$outdir"
out="$(cd "$outdir" && pwd)"
work="$out/ca"
mkdir -p "$work"
umask 077 # private keys readable by their owner only

# A minimal `openssl ca` set-up: it, unlike `openssl x509 -req`, takes explicit start and end
# dates (the expired test identity).
ca_config() { # $1 = folder of the CA
  cat >"$1/openssl.cnf" <<EOF
[ ca ]
default_ca = papertrack_ca
[ papertrack_ca ]
dir = $1
database = \$dir/index.txt
new_certs_dir = \$dir/issued
serial = \$dir/serial
crlnumber = \$dir/crlnumber
default_md = sha256
default_crl_days = $days
policy = any_policy
unique_subject = no
copy_extensions = none
[ any_policy ]
commonName = supplied
organizationName = optional
[ identity ]
basicConstraints = critical, CA:false
keyUsage = critical, digitalSignature, keyEncipherment
EOF
  mkdir -p "$1/issued"
  : >"$1/index.txt"
  echo 01 >"$1/serial"
  echo 01 >"$1/crlnumber"
}

make_ca() { # $1 = folder, $2 = common name
  mkdir -p "$1"
  openssl req -x509 -newkey rsa:2048 -nodes -sha256 -days "$days" -keyout "$1/key.pem" \
    -out "$1/cert.pem" -subj "/O=papertrack test/CN=$2" \
    -addext "basicConstraints=critical,CA:true" -addext "keyUsage=critical,keyCertSign,cRLSign,digitalSignature" \
    2>/dev/null
  ca_config "$1"
}

# $1 = CA folder, $2 = identity folder, $3 = common name, optional $4 $5 = start and end date
# (YYYYMMDDHHMMSSZ) instead of now .. now + days.
make_identity() {
  mkdir -p "$2"
  openssl req -new -newkey rsa:2048 -nodes -sha256 -keyout "$2/key.pem" -out "$2/request.csr" \
    -subj "/O=papertrack test/CN=$3" 2>/dev/null
  local dates=(-days "$days")
  [[ $# -ge 5 ]] && dates=(-startdate "$4" -enddate "$5")
  openssl ca -batch -config "$1/openssl.cnf" -extensions identity -notext -in "$2/request.csr" \
    -cert "$1/cert.pem" -keyfile "$1/key.pem" "${dates[@]}" -out "$2/cert.pem" 2>/dev/null ||
    fail "openssl ca could not sign the identity $3"
  rm -f "$2/request.csr"
}

# $1 = CA folder: its certificate revocation list, from its index (every certificate it revoked so
# far; none at first), valid --days like everything else (an expired list fails every check).
write_crl() {
  openssl ca -batch -config "$1/openssl.cnf" -gencrl -cert "$1/cert.pem" -keyfile "$1/key.pem" \
    -out "$1/crl.pem" 2>/dev/null || fail "openssl ca could not write the revocation list of $1"
}
# $1 = CA folder, $2 = identity folder: the identity's certificate revoked (the CRL is written
# afterwards).
revoke() {
  openssl ca -batch -config "$1/openssl.cnf" -revoke "$2/cert.pem" -cert "$1/cert.pem" \
    -keyfile "$1/key.pem" 2>/dev/null || fail "openssl ca could not revoke $2/cert.pem"
}

subject_of() { openssl x509 -noout -subject -nameopt RFC2253 -in "$1" | sed 's/^subject=//'; }

# $1 = XML document, $2 = signed output (S/MIME, what Cyclone's access control reads), optional
# $3 = the signing CA's folder (default: the permissions CA).
sign() {
  local ca="${3:-$work/permissions}"
  openssl smime -sign -text -in "$1" -out "$2" -signer "$ca/cert.pem" -inkey "$ca/key.pem"
}

if [[ -n "$revoke_name" ]]; then
  [[ -r "$work/identity/openssl.cnf" && -r "$out/$revoke_name/cert.pem" ]] ||
    fail "$out has no identity $revoke_name of this script (no ca/identity/ or $revoke_name/cert.pem)"
  revoke "$work/identity" "$out/$revoke_name"
  write_crl "$work/identity"
  echo "make_identities.sh: $revoke_name revoked; $work/identity/crl.pem rewritten (restart every process to apply it)"
  exit 0
fi

make_ca "$work/identity" "papertrack test identity CA"
make_ca "$work/permissions" "papertrack test permissions CA"

# The governance: no participant without a valid identity and permissions joins; discovery and
# liveliness are protected; RobotCommand (it moves hands) is encrypted with origin
# authentication; every other topic is signed (a MAC over each submessage, payload included)
# and needs a permission to be read or written.
topic_rule() { # $1 = topic expression, $2 = metadata protection, $3 = data protection
  cat <<EOF
        <topic_rule>
          <topic_expression>$1</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>$2</metadata_protection_kind>
          <data_protection_kind>$3</data_protection_kind>
        </topic_rule>
EOF
}
{
  cat <<EOF
<?xml version="1.0" encoding="utf-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-Security/20170801/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains>
        <id_range><min>0</min><max>230</max></id_range>
      </domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>SIGN</liveliness_protection_kind>
      <rtps_protection_kind>NONE</rtps_protection_kind>
      <topic_access_rules>
EOF
  topic_rule RobotCommand ENCRYPT_WITH_ORIGIN_AUTHENTICATION ENCRYPT
  topic_rule '*' SIGN NONE
  cat <<EOF
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
EOF
} >"$out/governance.xml"
sign "$out/governance.xml" "$out/governance.p7s"

utc() { date -u -d "$1" +%Y-%m-%dT%H:%M:%SZ; }
not_before="$(utc '-1 day')"
not_after="$(utc "+$days days")"

topics_xml() { # a space-separated list of topic names (or patterns) -> <topics>..</topics>
  echo "          <topics>"
  local names t
  read -r -a names <<<"$1" # split on spaces only: no glob expansion of a pattern such as *
  for t in "${names[@]}"; do echo "            <topic>$t</topic>"; done
  echo "          </topics>"
}
# $1 = identity folder, $2 = space-separated published topics, $3 = subscribed topics, optional
# $4 = the signing CA's folder. Partitions "*": every partition, the default one ("") included.
write_permissions() {
  local subject
  subject="$(subject_of "$1/cert.pem")"
  {
    cat <<EOF
<?xml version="1.0" encoding="utf-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-Security/20170801/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="$(basename "$1")">
      <subject_name>$subject</subject_name>
      <validity>
        <not_before>$not_before</not_before>
        <not_after>$not_after</not_after>
      </validity>
      <allow_rule>
        <domains>
          <id_range><min>0</min><max>230</max></id_range>
        </domains>
EOF
    if [[ -n "$2" ]]; then
      echo "        <publish>"
      topics_xml "$2"
      echo "          <partitions><partition>*</partition></partitions>"
      echo "        </publish>"
    fi
    if [[ -n "$3" ]]; then
      echo "        <subscribe>"
      topics_xml "$3"
      echo "          <partitions><partition>*</partition></partitions>"
      echo "        </subscribe>"
    fi
    cat <<EOF
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
EOF
  } >"$1/permissions.xml"
  sign "$1/permissions.xml" "$1/permissions.p7s" "${4:-}"
}

# $1 = role (its folder in OUTDIR), $2 = identity CA certificate the participant trusts, optional
# $3 = permissions CA certificate, $4 = governance and $5 = the revocation list of the identity CA
# it trusts (default: the deployment's). The loopback configuration with a <Security> section
# before </Domain>. Cyclone checks every certificate (its own and each remote participant's)
# against the revocation list, read when the participant is created.
write_config() {
  local dir="$out/$1"
  local permissions_ca="${3:-$work/permissions/cert.pem}"
  local governance="${4:-$out/governance.p7s}"
  local crl="${5:-$work/identity/crl.pem}"
  local security
  security="    <Security>
      <Authentication>
        <Library path=\"$plugin_dir/libdds_security_auth.so\" initFunction=\"init_authentication\" finalizeFunction=\"finalize_authentication\"/>
        <IdentityCA>file:$2</IdentityCA>
        <IdentityCertificate>file:$dir/cert.pem</IdentityCertificate>
        <PrivateKey>file:$dir/key.pem</PrivateKey>
        <CRL>file:$crl</CRL>
      </Authentication>
      <AccessControl>
        <Library path=\"$plugin_dir/libdds_security_ac.so\" initFunction=\"init_access_control\" finalizeFunction=\"finalize_access_control\"/>
        <PermissionsCA>file:$permissions_ca</PermissionsCA>
        <Governance>file:$governance</Governance>
        <Permissions>file:$dir/permissions.p7s</Permissions>
      </AccessControl>
      <Cryptographic>
        <Library path=\"$plugin_dir/libdds_security_crypto.so\" initFunction=\"init_crypto\" finalizeFunction=\"finalize_crypto\"/>
      </Cryptographic>
    </Security>"
  awk -v security="$security" -v role="$1" '
    /<\/Domain>/ { print security }
    { print }
    /<CycloneDDS/ && !done { print "  <!-- DDS Security: role " role " (deploy/security/make_identities.sh) -->"; done = 1 }
  ' "$loopback_xml" >"$out/$1.xml"
}

# Role -> published topics | subscribed topics (docs/security.md has the table; topic names as
# in docs/topics.md).
declare -A publishes=(
  [capture]="Paper2D CameraInfo"
  [modeller]="Paper3D"
  [task]="RobotCommand TaskState"
  [robot]="RobotState WorldState"
  [monitor]=""
  [demo]=""
)
declare -A subscribes=(
  [capture]="WorldState"
  [modeller]="Paper2D CameraInfo"
  [task]="Paper3D RobotState"
  [robot]="RobotCommand"
  [monitor]="*"
  [demo]="Paper2D Paper3D WorldState TaskState RobotState CameraInfo"
)
for role in capture modeller task robot monitor demo; do
  make_identity "$work/identity" "$out/$role" "papertrack-$role"
  write_permissions "$out/$role" "${publishes[$role]}" "${subscribes[$role]}"
  write_config "$role" "$work/identity/cert.pem"
done

if [[ $test_identities -eq 1 ]]; then
  # A capture whose certificate expired long ago (valid permissions: only the certificate is
  # wrong).
  make_identity "$work/identity" "$out/expired" "papertrack-expired" 20200101000000Z 20200201000000Z
  write_permissions "$out/expired" "${publishes[capture]}" "${subscribes[capture]}"
  write_config expired "$work/identity/cert.pem"
  # A capture signed by a CA that the deployment does not trust; it trusts its own CA, so it
  # starts and offers its identity, which every other participant refuses.
  make_ca "$work/untrusted" "papertrack untrusted CA"
  make_identity "$work/untrusted" "$out/untrusted" "papertrack-untrusted"
  write_permissions "$out/untrusted" "${publishes[capture]}" "${subscribes[capture]}"
  write_crl "$work/untrusted"
  write_config untrusted "$work/untrusted/cert.pem" "" "" "$work/untrusted/crl.pem"
  # A capture whose certificate the identity CA revoked (valid dates and permissions: only the
  # revocation list says no). revoked.xml names the list like every role; revoked-nocrl.xml is
  # the configuration its holder would write without it, so that its own participant starts and
  # the others must refuse it.
  make_identity "$work/identity" "$out/revoked" "papertrack-revoked"
  write_permissions "$out/revoked" "${publishes[capture]}" "${subscribes[capture]}"
  revoke "$work/identity" "$out/revoked"
  write_config revoked "$work/identity/cert.pem"
  grep -v '<CRL>' "$out/revoked.xml" >"$out/revoked-nocrl.xml"
  # The capture's own identity (a stolen key) with permissions it wrote itself, to publish
  # everything, signed by a CA of its own (which also signs its copy of the governance, as its
  # local check needs): it starts and creates any writer; the others check its permissions
  # against the real permissions CA and refuse them.
  mkdir -p "$out/forged"
  cp "$out/capture/cert.pem" "$out/capture/key.pem" "$out/forged/"
  make_ca "$work/forged" "papertrack forged permissions CA"
  write_permissions "$out/forged" "*" "*" "$work/forged"
  sign "$out/governance.xml" "$out/forged/governance.p7s" "$work/forged"
  write_config forged "$work/identity/cert.pem" "$work/forged/cert.pem" "$out/forged/governance.p7s"
fi
write_crl "$work/identity"
echo "make_identities.sh: identities, governance and permissions in $out (valid $days days; plugins in $plugin_dir)"
