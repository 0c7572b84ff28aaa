#!/usr/bin/env bash
# A DDS Security keystore in the SROS2 layout (what `ros2 security create_keystore` and
# `create_enclave` make), with openssl: one CA in both roles (identity and permissions),
# a signed governance, and per enclave an identity certificate and a signed permissions
# document.
#
#   launch_scripts/keystore.sh create KEYSTORE [--namespace NS] [--domain ID] [--days N]
#       the CA, the governance, and one enclave per node of the graph (/sim_robot,
#       /cop_estimator, /state_estimator, /balance_controller, /bag_recorder), each
#       allowed to publish exactly the topics its node writes and to subscribe exactly
#       the topics it reads (the topic table of README.md, under namespace NS), plus its
#       parameter services, /rosout, /parameter_events and ros_discovery_info.
#   launch_scripts/keystore.sh enclave KEYSTORE ENCLAVE [--node FQN] [--pub TOPIC]...
#       [--sub TOPIC]... [--days N] [--not-before YYYYMMDDHHMMSSZ --not-after ...]
#       one more enclave (a keystore without a CA gets one first): the node FQN's
#       built-in topics and services (when --node is given) and the ROS topics named.
#
# Topics are ROS names (`/cop`, `joint_states` under the namespace); permissions carry their
# DDS names (`rt/cop`, `rq/<node>/get_parametersRequest`). --domain limits the governance
# and every grant to one ROS domain (default: all, 0-232). Nothing is overwritten: an
# existing enclave is an error, so a keystore's CA never changes under its enclaves.
# The layout: KEYSTORE/{public,private}/ (ca.cert.pem, ca.key.pem, and the identity_ca
# and permissions_ca links to them), KEYSTORE/enclaves/governance.{xml,p7s}, and
# KEYSTORE/enclaves/<enclave>/ with cert.pem, key.pem, identity_ca.cert.pem,
# permissions_ca.cert.pem, governance.p7s, permissions.{xml,p7s}: the files rcl's
# ROS_SECURITY_KEYSTORE + --enclave resolve to (docs/security.md).
set -euo pipefail

usage() {
  sed -n '2,/^set -euo/p' "$0" | sed -e '/^set -euo/d' -e 's/^# \{0,1\}//' >&2
  exit 2
}
die() { echo "keystore.sh: $*" >&2; exit 2; }
[[ $# -ge 2 ]] || usage
CMD=$1
KS=$2
shift 2

DOMAIN=
DAYS=3650
NAMESPACE=
NODE=
NOT_BEFORE=
NOT_AFTER=
PUBS=()
SUBS=()
ENCLAVE=
if [[ $CMD == enclave ]]; then
  [[ $# -ge 1 ]] || usage
  ENCLAVE=$1
  shift
fi
while [[ $# -gt 0 ]]; do
  case $1 in
    --namespace) NAMESPACE=${2:?--namespace needs a value}; shift 2 ;;
    --domain) DOMAIN=${2:?--domain needs a value}; shift 2 ;;
    --days) DAYS=${2:?--days needs a value}; shift 2 ;;
    --node) NODE=${2:?--node needs a value}; shift 2 ;;
    --pub) PUBS+=("${2:?--pub needs a topic}"); shift 2 ;;
    --sub) SUBS+=("${2:?--sub needs a topic}"); shift 2 ;;
    --not-before) NOT_BEFORE=${2:?--not-before needs a date}; shift 2 ;;
    --not-after) NOT_AFTER=${2:?--not-after needs a date}; shift 2 ;;
    *) die "unknown option $1" ;;
  esac
done
[[ -z $DOMAIN || $DOMAIN =~ ^[0-9]+$ && $DOMAIN -le 232 ]] || die "--domain $DOMAIN: not a ROS domain id (0-232)"
[[ $DAYS =~ ^[1-9][0-9]*$ ]] || die "--days $DAYS: not a positive number of days"
[[ -z $NAMESPACE || $NAMESPACE =~ ^(/[A-Za-z_][A-Za-z0-9_]*)+$ ]] || die "--namespace $NAMESPACE: not an absolute ROS namespace"
command -v openssl >/dev/null || die "openssl is not installed"

# The node graph (README.md's topic table; planar and URDF models together): what each
# node publishes | subscribes, as ROS names relative to the namespace. The controller
# also reads load_cells and imu: with `inputs: sensors` it composes the two estimators
# and reads the sensors itself (docs/nodes.md).
graph_pub() {
  case $1 in
    sim_robot) echo "/clock joint_states load_cells sim/ground_truth sim/robot_state loop_timing commander imu /tf markers" ;;
    cop_estimator) echo "cop" ;;
    state_estimator) echo "kinematic_state robot_description /tf_static /tf" ;;
    balance_controller) echo "joint_commands controller/status controller/markers" ;;
    bag_recorder) echo "" ;;
  esac
}
graph_sub() {
  case $1 in
    sim_robot) echo "joint_commands" ;;
    cop_estimator) echo "load_cells /clock" ;;
    state_estimator) echo "joint_states imu cop /clock" ;;
    balance_controller) echo "kinematic_state cop joint_states load_cells imu loop_timing commander /clock" ;;
    bag_recorder)
      local n
      for n in sim_robot cop_estimator state_estimator balance_controller; do graph_pub $n; done
      echo "controller/status /rosout /parameter_events" ;;
  esac
}
GRAPH_NODES="sim_robot cop_estimator state_estimator balance_controller bag_recorder"
# The parameter services every node serves (docs/nodes.md), as rcl names them.
SERVICES="describe_parameters get_parameter_types get_parameters list_parameters set_parameters set_parameters_atomically"

# A ROS topic name to its DDS topic name (rt/ prefix, namespace and ~ expanded).
dds_name() {
  local t=$1 fqn=$2
  case $t in
    /*) echo "rt$t" ;;
    "~"/*) echo "rt$fqn/${t#\~/}" ;;
    *) echo "rt$NAMESPACE/$t" ;;
  esac
}

domains_xml() {
  if [[ -n $DOMAIN ]]; then
    echo "<id>$DOMAIN</id>"
  else
    echo "<id_range><min>0</min><max>232</max></id_range>"
  fi
}

init() {
  [[ -f $KS/public/ca.cert.pem ]] && return 0
  mkdir -p "$KS/public" "$KS/private" "$KS/enclaves"
  chmod 700 "$KS/private"
  openssl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:prime256v1 -out "$KS/private/ca.key.pem" 2>/dev/null
  openssl req -x509 -new -key "$KS/private/ca.key.pem" -subj "/CN=balance_keystore_ca_$(openssl rand -hex 4)" \
    -days "$DAYS" -sha256 -addext "basicConstraints=critical,CA:true" \
    -addext "keyUsage=critical,keyCertSign,cRLSign,digitalSignature" -out "$KS/public/ca.cert.pem"
  for role in identity_ca permissions_ca; do
    ln -sf ca.cert.pem "$KS/public/$role.cert.pem"
    ln -sf ca.key.pem "$KS/private/$role.key.pem"
  done
  # Governance: no unauthenticated participant, join access control, encrypted discovery
  # and liveliness, and every topic (rt/, rq/, rr/ and ros_discovery_info) with read and
  # write access control, encrypted and signed metadata (AES-GCM authenticates what it
  # encrypts) and encrypted data.
  cat >"$KS/enclaves/governance.xml" <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains>$(domains_xml)</domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>NONE</rtps_protection_kind>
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
  sign "$KS/enclaves/governance.xml" "$KS/enclaves/governance.p7s"
}

# S/MIME (PKCS#7, detached, text) signature by the permissions CA, as the spec and
# sros2 sign governance and permissions.
sign() {
  openssl smime -sign -text -in "$1" -out "$2" -signer "$KS/public/permissions_ca.cert.pem" \
    -inkey "$KS/private/permissions_ca.key.pem"
}

topics_xml() {  # topics_xml DDS_NAME...
  local t
  echo "<topics>"
  for t in "$@"; do echo "            <topic>$t</topic>"; done
  echo "          </topics>"
}

# make_enclave ENCLAVE FQN "PUB..." "SUB..."
make_enclave() {
  local enclave=$1 fqn=$2 pubs=$3 subs=$4
  [[ $enclave =~ ^(/[A-Za-z_][A-Za-z0-9_]*)+$ ]] || die "enclave $enclave: not an absolute enclave path (/a/b)"
  local dir=$KS/enclaves${enclave}
  [[ -e $dir ]] && die "enclave $enclave already exists in $KS"
  mkdir -p "$dir"
  openssl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:prime256v1 -out "$dir/key.pem" 2>/dev/null
  chmod 600 "$dir/key.pem"
  openssl req -new -key "$dir/key.pem" -subj "/CN=${enclave//\//\\/}" -out "$dir/csr.pem"
  # openssl ca with a throwaway database: it takes explicit start and end dates (an
  # expired certificate for the tests, too), which `openssl x509 -req` of OpenSSL 3.0 does not.
  local db
  db=$(mktemp -d)
  touch "$db/index.txt"
  cat >"$db/ca.cnf" <<EOF
[ca]
default_ca = ks
[ks]
database = $db/index.txt
new_certs_dir = $db
serial = $db/serial
default_md = sha256
policy = any
unique_subject = no
copy_extensions = none
x509_extensions = enclave
[any]
commonName = supplied
[enclave]
basicConstraints = CA:false
keyUsage = critical,digitalSignature,keyAgreement
EOF
  openssl rand -hex 8 >"$db/serial"
  local dates=(-days "$DAYS")
  [[ -n $NOT_BEFORE ]] && dates+=(-startdate "$NOT_BEFORE")
  [[ -n $NOT_AFTER ]] && dates=(-startdate "${NOT_BEFORE:-$(date -u +%Y%m%d%H%M%SZ)}" -enddate "$NOT_AFTER")
  openssl ca -batch -notext -config "$db/ca.cnf" -cert "$KS/public/identity_ca.cert.pem" \
    -keyfile "$KS/private/identity_ca.key.pem" -in "$dir/csr.pem" -out "$dir/cert.pem" \
    "${dates[@]}" 2>/dev/null || { rm -rf "$db"; die "enclave $enclave: openssl ca refused the certificate"; }
  rm -rf "$db" "$dir/csr.pem"
  cp "$KS/public/identity_ca.cert.pem" "$dir/identity_ca.cert.pem"
  cp "$KS/public/permissions_ca.cert.pem" "$dir/permissions_ca.cert.pem"
  cp "$KS/enclaves/governance.p7s" "$dir/governance.p7s"

  local p s svc
  local pub_dds=() sub_dds=()
  if [[ -n $fqn ]]; then
    pub_dds+=(ros_discovery_info rt/rosout rt/parameter_events)
    sub_dds+=(ros_discovery_info)
    for svc in $SERVICES; do
      pub_dds+=("rr$fqn/${svc}Reply")
      sub_dds+=("rq$fqn/${svc}Request")
    done
  fi
  for p in $pubs; do pub_dds+=("$(dds_name "$p" "$fqn")"); done
  for s in $subs; do sub_dds+=("$(dds_name "$s" "$fqn")"); done
  local now until
  now=$(date -u +%Y-%m-%dT%H:%M:%S)
  until=$(date -u -d "+$DAYS days" +%Y-%m-%dT%H:%M:%S)
  {
    cat <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="${enclave}">
      <subject_name>CN=${enclave}</subject_name>
      <validity>
        <not_before>${now}</not_before>
        <not_after>${until}</not_after>
      </validity>
      <allow_rule>
        <domains>$(domains_xml)</domains>
EOF
    if [[ ${#pub_dds[@]} -gt 0 ]]; then
      echo "        <publish>"
      echo "          $(topics_xml "${pub_dds[@]}")"
      echo "        </publish>"
    fi
    if [[ ${#sub_dds[@]} -gt 0 ]]; then
      echo "        <subscribe>"
      echo "          $(topics_xml "${sub_dds[@]}")"
      echo "        </subscribe>"
    fi
    cat <<EOF
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
EOF
  } >"$dir/permissions.xml"
  sign "$dir/permissions.xml" "$dir/permissions.p7s"
  echo "keystore.sh: enclave $enclave in $KS (publishes ${#pub_dds[@]} topics, subscribes ${#sub_dds[@]})"
}

case $CMD in
  create)
    init
    for n in $GRAPH_NODES; do
      make_enclave "/$n" "$NAMESPACE/$n" "$(graph_pub $n)" "$(graph_sub $n)"
    done
    ;;
  enclave)
    init
    make_enclave "$ENCLAVE" "$NODE" "${PUBS[*]:-}" "${SUBS[*]:-}"
    ;;
  *) usage ;;
esac
