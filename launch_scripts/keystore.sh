#!/usr/bin/env bash
# keystore.sh: an SROS2 keystore for DDS Security, laid out as `ros2 security` lays it out
# (there is no ros2cli here, so this does with the openssl command line what
# `ros2 security create_keystore` and `ros2 security create_enclave` do).
#
#   launch_scripts/keystore.sh create_keystore KEYSTORE
#   launch_scripts/keystore.sh create_enclave KEYSTORE ENCLAVE [--subscribe-only]
#
# create_keystore makes one certificate authority (ECDSA P-256) that serves as both the
# identity CA and the permissions CA, and the domain's governance document, signed by it:
#
#   KEYSTORE/public/ca.cert.pem            identity_ca.cert.pem, permissions_ca.cert.pem -> it
#   KEYSTORE/private/ca.key.pem            identity_ca.key.pem, permissions_ca.key.pem -> it
#   KEYSTORE/enclaves/governance.xml       and governance.p7s (S/MIME, signed)
#
# The governance has sros2's default rules: no unauthenticated participants, join access
# control, discovery and liveliness encrypted, RTPS messages signed, and for every topic read
# and write access control with data and metadata encrypted. They hold for domains 0 to 232
# (sros2 writes the one ROS_DOMAIN_ID of its creation).
#
# create_enclave gives the enclave (a ROS name such as /blade_dynamics/blade_node) its key
# and certificate (X.509 v3, subject CN=ENCLAVE, not a CA, signed by the identity CA) and its
# permissions:
#
#   KEYSTORE/enclaves/ENCLAVE/{key.pem, cert.pem, permissions.xml, permissions.p7s,
#                              identity_ca.cert.pem, permissions_ca.cert.pem, governance.p7s}
#
# The permissions allow publishing and subscribing every topic (as sros2's default policy),
# or with --subscribe-only, subscribing every topic but publishing only ros_discovery_info (the
# RMW's graph) and parameter_events (every client library, rclpy, rclcpp and ros2-client,
# creates that writer with the node and fails without it): a monitor that may read but neither
# command, nor call a service, nor answer one, nor write /rosout. DDS permissions name topics,
# not senders, so a writer of a shared topic can write any node's name into it: a monitor that
# could write rt/rosout or rr/* could speak for the node there. What is left is
# parameter_events, which no ROS 2 node can do without. A monitor runs with its rosout off and
# no parameter services (rclpy: Node(..., enable_rosout=False, start_parameter_services=False);
# ros2-client: NodeOptions::new().enable_rosout(false).start_parameter_services(false)).
#
# A node finds its enclave as rcl does: ROS_SECURITY_ENABLE=true, ROS_SECURITY_KEYSTORE=KEYSTORE,
# the enclave from `--ros-args --enclave ENCLAVE` or ROS_SECURITY_ENCLAVE_OVERRIDE, and
# ROS_SECURITY_STRATEGY=Enforce to refuse to start without it (docs/node.md, "DDS Security (SROS2)").
set -euo pipefail
say() { echo "keystore.sh: $*" >&2; }
usage() {
  sed -n '6,7p' "$0" | sed 's/^# *//' >&2
  exit 2
}
command -v openssl >/dev/null || { say "openssl is needed (apt-get install openssl)"; exit 2; }
DAYS=3650

# A signed S/MIME copy (.p7s) of an XML document, as DDS Security reads it.
sign() { # XML P7S KEYSTORE
  openssl smime -sign -text -in "$1" -out "$2" \
    -signer "$3/public/permissions_ca.cert.pem" -inkey "$3/private/permissions_ca.key.pem"
}

create_keystore() {
  local ks=$1
  [[ -e $ks/public/ca.cert.pem ]] && { say "$ks holds a keystore already"; exit 2; }
  mkdir -p "$ks/public" "$ks/private" "$ks/enclaves"
  (umask 077 && openssl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:P-256 \
    -out "$ks/private/ca.key.pem" 2>/dev/null)
  openssl req -x509 -new -sha256 -key "$ks/private/ca.key.pem" -days "$DAYS" \
    -subj "/CN=sros2CA" -out "$ks/public/ca.cert.pem"
  for role in identity_ca permissions_ca; do
    ln -sf ca.cert.pem "$ks/public/$role.cert.pem"
    ln -sf ca.key.pem "$ks/private/$role.key.pem"
  done
  cat >"$ks/enclaves/governance.xml" <<'EOF'
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains>
        <id_range><min>0</min><max>232</max></id_range>
      </domains>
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
  sign "$ks/enclaves/governance.xml" "$ks/enclaves/governance.p7s" "$ks"
  say "keystore in $ks"
}

create_enclave() {
  local ks=$1 enclave=$2 publish=$3
  [[ -e $ks/public/ca.cert.pem ]] || { say "$ks holds no keystore: create_keystore first"; exit 2; }
  # A ROS name: absolute, of components of letters, digits and underscores.
  if ! [[ $enclave =~ ^(/[A-Za-z_][A-Za-z0-9_]*)+$ && ${#enclave} -le 255 ]]; then
    say "enclave '$enclave' is not a ROS name: it must start with / and its components be letters, digits and underscores (at most 255 characters in all)"
    exit 2
  fi
  local dir=$ks/enclaves${enclave}
  [[ -e $dir/cert.pem ]] && { say "enclave $enclave exists already in $ks"; exit 2; }
  mkdir -p "$dir"
  (umask 077 && openssl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:P-256 \
    -out "$dir/key.pem" 2>/dev/null)
  openssl req -new -sha256 -key "$dir/key.pem" -subj "/CN=${enclave//\//\\/}" -out "$dir/cert.csr"
  openssl x509 -req -sha256 -in "$dir/cert.csr" -days "$DAYS" -set_serial "0x$(openssl rand -hex 8)" \
    -CA "$ks/public/identity_ca.cert.pem" -CAkey "$ks/private/identity_ca.key.pem" \
    -extfile <(echo "basicConstraints=critical,CA:false") -out "$dir/cert.pem" 2>/dev/null
  rm -f "$dir/cert.csr"
  ln -sfr "$ks/public/identity_ca.cert.pem" "$dir/identity_ca.cert.pem"
  ln -sfr "$ks/public/permissions_ca.cert.pem" "$dir/permissions_ca.cert.pem"
  ln -sfr "$ks/enclaves/governance.p7s" "$dir/governance.p7s"
  local from to rule
  from=$(date -u +%Y-%m-%dT%H:%M:%S)
  to=$(date -u -d "+$DAYS days" +%Y-%m-%dT%H:%M:%S)
  # Subscribe-only still publishes what every ROS 2 node must: the graph info and its
  # parameter events. Not rt/rosout nor rr/*: those are shared by every node, and whoever
  # may write them may write any node's name into them (issue 19.7).
  local topics="<topic>ros_discovery_info</topic><topic>rt/parameter_events</topic>"
  [[ $publish == yes ]] && topics="<topic>*</topic>"
  rule="<publish><topics>$topics</topics></publish>
        <subscribe><topics><topic>*</topic></topics></subscribe>"
  cat >"$dir/permissions.xml" <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="$enclave">
      <subject_name>CN=$enclave</subject_name>
      <validity>
        <not_before>$from</not_before>
        <not_after>$to</not_after>
      </validity>
      <allow_rule>
        <domains>
          <id_range><min>0</min><max>232</max></id_range>
        </domains>
        $rule
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
EOF
  sign "$dir/permissions.xml" "$dir/permissions.p7s" "$ks"
  say "enclave $enclave in $dir"
}

(($# >= 2)) || usage
case $1 in
  create_keystore)
    (($# == 2)) || usage
    create_keystore "$2"
    ;;
  create_enclave)
    (($# == 3 || $# == 4)) || usage
    publish=yes
    if (($# == 4)); then
      [[ $4 == --subscribe-only ]] || usage
      publish=no
    fi
    create_enclave "$2" "$3" "$publish"
    ;;
  *) usage ;;
esac
